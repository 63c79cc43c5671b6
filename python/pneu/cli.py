"""The ``pneu`` command line."""

from __future__ import annotations

import argparse
import sys

from pneu._pneu import Tuning


def _tune(args: argparse.Namespace) -> int:
    bcl = None if args.bcl == "min" else float(args.bcl)
    try:
        t = Tuning(args.mass, args.kcl, bcl)
    except ValueError as e:
        print(f"pneu tune: {e}", file=sys.stderr)
        return 2
    print(f"Kcl = {t.kcl_n_per_m:.6g} N/m   Bcl = {t.bcl_n_s_per_m:.6g} N*s/m   M = {args.mass:g} kg")
    print(f"C1  = {t.c1_per_s:.6g} 1/s")
    print(f"C2  = {t.c2_per_s:.6g} 1/s")
    print(f"wn  = {t.natural_frequency_rad_s:.6g} rad/s")
    print(f"xi  = {t.damping_ratio:.6g}")
    print(f"G   = {t.static_gain_m_per_n:.6g} m/N")
    return 0


def _number_or_min(s: str) -> str:
    if s != "min":
        float(s)  # argparse turns the ValueError into a usage error (exit 2)
    return s


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pneu`` console script; returns the exit code."""
    p = argparse.ArgumentParser(prog="pneu", description="pneu: electro-pneumatic actuator toolkit")
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("tune", help="(Kcl, Bcl) -> C1, C2, wn, xi, eq. (36)-(50) of [Abry16]")
    t.add_argument("--kcl", type=float, required=True, help="closed-loop stiffness Kcl (N/m)")
    t.add_argument("--bcl", type=_number_or_min, default="min", help="closed-loop damping Bcl (N*s/m) or 'min'")
    t.add_argument("--mass", type=float, default=125.0, help="moving mass M (kg), default 125")
    t.set_defaults(func=_tune)
    args = p.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())

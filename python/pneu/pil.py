"""Processor in the loop from Python: the bench's controller runs in the firmware on an
emulated Cortex-M4F (QEMU's ``mps2-an386``), the realistic bench on the host, one framed
message per sample; the same ``f32`` controller then runs on the host alone, and the two traces
must be identical in every signal and sample (``pneu run SCENARIO --pil m4f``).

It needs a clone of the repository: ``qemu-system-arm`` and the firmware's ``pil`` image, built
by ``cd firmware && cargo build --release --target thumbv7em-none-eabihf --features
board-mps2-an386 --bin pil`` (``./firmware/run`` builds it too)."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Union

from pneu import _pneu
from pneu.files import PathLike
from pneu.report import Record
from pneu.results import SimResult, _scenario_and_bench

if TYPE_CHECKING:
    from pneu.files import Bench, Scenario

#: Where ``cargo build`` in ``firmware/`` puts the image, from the repository's root.
IMAGE = Path("firmware/target/thumbv7em-none-eabihf/release/pil")
BUILD = ("cd firmware && cargo build --release --target thumbv7em-none-eabihf "
         "--features board-mps2-an386 --bin pil")


@dataclasses.dataclass
class PilRun:
    """A scenario run with the controller on the target (``result``: its trace and report,
    judged as any run) and checked against the same ``f32`` controller on the host."""

    #: The target's run.
    result: SimResult
    #: ``None`` when the two traces are identical, else the first ``(sample, time_s, signal)``
    #: where they differ.
    difference: tuple[int, float, str] | None
    #: Instructions per step on the target (SysTick under QEMU's ``-icount``): mean and largest.
    instructions_mean: int
    instructions_max: int
    #: The comparison in words, ending in ``MATCH`` or ``MISMATCH``.
    comparison: str
    #: Wall time of both runs (s).
    wall_s: float

    @property
    def identical(self) -> bool:
        """Whether the target's trace equals the host-only run's, bit for bit."""
        return self.difference is None

    def verdict(self) -> str:
        """One line: the match and the instructions per step."""
        return (f"processor in the loop on the Cortex-M4F: {len(self.result)} samples in {self.wall_s:.1f} s, "
                f"instructions per step mean {self.instructions_mean} max {self.instructions_max}; {self.comparison}")


def find_image(elf: PathLike | None = None) -> Path:
    """The firmware's ``pil`` image: ``elf``, else ``$PNEU_PIL_ELF``, else :data:`IMAGE` under the
    current folder or one of its parents. A missing one is a ``ValueError`` that says how to
    build it; so is a missing ``qemu-system-arm``."""
    if shutil.which("qemu-system-arm") is None:
        raise ValueError("processor in the loop needs qemu-system-arm (Debian/Ubuntu: apt-get install qemu-system-arm)")
    given = elf if elf is not None else os.environ.get("PNEU_PIL_ELF")
    if given is not None:
        p = Path(given)
        if not p.is_file():
            raise ValueError(f"the PIL image {p} does not exist; build it from a clone with: {BUILD}")
        return p
    for root in [Path.cwd(), *Path.cwd().parents]:
        if (root / IMAGE).is_file():
            return root / IMAGE
    raise ValueError(f"no PIL image at {IMAGE} here or above; build it from a clone with: {BUILD} "
                     "(or give its path, or set PNEU_PIL_ELF)")


def simulate_pil(
    scenario: Union["Scenario", PathLike],
    bench: Union["Bench", PathLike, None] = None,
    *,
    elf: PathLike | None = None,
    uart: bool = False,
    allow_infeasible: bool = False,
    kcl_n_per_m: float | None = None,
    bcl_n_s_per_m: float | None = None,
) -> PilRun:
    """Run ``scenario`` on ``bench`` (as :func:`pneu.simulate` takes them) with the bench's
    controller, the [Abry16] servo controller or the [Zheng16] predictive one, in the firmware on
    the emulated Cortex-M4F, and again with the same ``f32`` controller on the host. ``elf`` is
    the firmware's ``pil`` image (:func:`find_image`); ``uart`` takes QEMU's UART (about 450
    samples a second) in place of the semihosting pipes (about 18 000). A link failure or a
    controller the target does not run is a ``RuntimeError``."""
    sc, b = _scenario_and_bench(scenario, bench)
    image = find_image(elf)
    report, trace, difference, (mean, top), comparison, wall = _pneu.simulate_pil(
        os.fspath(image), sc._handle(), b._handle(), uart, allow_infeasible, kcl_n_per_m, bcl_n_s_per_m)
    r = SimResult(trace, sc["name"])
    r.report = Record(json.loads(report))
    return PilRun(r, difference, mean, top, comparison, wall)

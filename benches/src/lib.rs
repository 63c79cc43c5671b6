//! Criterion benchmarks of pneu live in `benches/`; this crate has no library code.

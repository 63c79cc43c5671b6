//! Tests of the crate's test-only parts (the worked examples of `docs/extending.md`).

mod extending;

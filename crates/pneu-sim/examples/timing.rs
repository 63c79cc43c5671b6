//! Wall time of [Abry16] test 1 (25 s simulated) on the realistic and the ideal bench, and
//! the Table III results against the plant step.
#![allow(missing_docs, clippy::unwrap_used)]
fn main() {
    use pneu_sim::bench::Abry16Bench;
    use pneu_sim::metrics::abry16_stiffness;
    let sc = pneu_sim::scenario::abry16::test1();
    let reference: Vec<f64> = abry16_stiffness(
        &pneu_sim::run_abry16(&Abry16Bench { plant_step_s: 2.5e-5, ..Abry16Bench::realistic() }, &sc).unwrap(),
        &sc,
    )
    .iter()
    .map(|m| m.kclm_n_per_m)
    .collect();
    for h in [1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3] {
        let b = Abry16Bench { plant_step_s: h, ..Abry16Bench::realistic() };
        let t0 = std::time::Instant::now();
        let tr = pneu_sim::run_abry16(&b, &sc).unwrap();
        let dt = t0.elapsed().as_secs_f64();
        let ms = abry16_stiffness(&tr, &sc);
        let worst = ms.iter().zip(&reference).map(|(m, r)| ((m.kclm_n_per_m - r) / r).abs()).fold(0.0, f64::max);
        println!(
            "h {h:e}: {:.3} s wall, {:.0}x real time, worst Kclm change vs h=2.5e-5: {:.2e}",
            dt,
            sc.duration_s / dt,
            worst
        );
    }
}

/* pneu's C interface, end to end: the [Abry16] servo controller, the [Zheng16] predictive
 * controller and the PID spring, each initialised from its defaults, retuned and stepped on
 * the same measurement sequence as the Rust workload pneu_fw_common::capi_workload. Prints the
 * FNV-1a digest of every output beside the Rust one (expected.h) and exits non-zero on a
 * mismatch or an error. Builds for the host (platform_host.c) and for a Cortex-M4F under QEMU
 * (platform_semihosting.c). Compile with -ffp-contract=off: Rust never fuses a*b + c. */
#include <math.h>
#include <stdint.h>

#include "expected.h"
#include "platform.h"
#include "pneu.h"

#define SAMPLES 1000

typedef struct { uint64_t h; } digest_t;

static void push(digest_t *d, uint32_t v) {
    for (int i = 0; i < 4; i++) {
        d->h ^= (v >> (8 * i)) & 0xffu;
        d->h *= 0x00000100000001b3ull;
    }
}

static void push_f32(digest_t *d, float x) {
    union { float f; uint32_t u; } b = { .f = x };
    push(d, b.u);
}

/* pneu_fw_common::capi_measurement: integer arithmetic, then the same float operations */
static PneuMeasurement measurement(unsigned k, int spring) {
    PneuMeasurement m;
    m.position_m = k == 700 ? NAN : ((float)(k % 200) - 100.0f) * 1e-5f;
    m.velocity_m_s = ((float)(k % 50) - 25.0f) * 1e-3f;
    float p0 = spring ? 101325.0f : 4e5f, dp = spring ? 500.0f : 100.0f;
    m.pressure_p_pa = p0 + (float)(k % 100) * dp;
    m.pressure_n_pa = p0 + (float)(k % 70) * dp;
    return m;
}

static int check(const char *what, uint64_t got, uint64_t want) {
    pneu_out("C example on ");
    pneu_out(PNEU_PLATFORM);
    pneu_out(": ");
    pneu_out(what);
    pneu_out(" digest ");
    pneu_out_hex(got);
    pneu_out(", Rust ");
    pneu_out_hex(want);
    pneu_out(got == want ? ": MATCH\n" : ": MISMATCH\n");
    return got == want;
}

static int fail(const char *what, const PneuError *e) {
    pneu_out("FAIL: ");
    pneu_out(what);
    pneu_out(": ");
    pneu_out((const char *)e->message);
    pneu_out("\n");
    return 1;
}

/* the controllers live in static storage of the size pneu.h states */
static PneuServo servo;
static PneuPredictive predictive;
static PneuPidSpring pid;

int pneu_demo(void) {
    PneuError err;
    static float table[PNEU_MAX_TABLE_FLOATS];
    size_t np, nu;
    float neutral;
    if (pneu_default_table(table, PNEU_MAX_TABLE_FLOATS, &np, &nu, &neutral) != PNEU_OK) {
        pneu_out("FAIL: pneu_default_table\n");
        return 1;
    }
    const float *pressures = table, *voltages = table + np, *flows = table + np + nu;
    PneuBacksteppingParams bp;
    pneu_backstepping_params_default(&bp);
    /* a clear error names the parameter and its bound */
    PneuBacksteppingParams bad = bp;
    bad.bcl_n_s_per_m = 1000.0f;
    if (pneu_servo_init(&servo, &bad, pressures, np, voltages, nu, flows, neutral, &err) != PNEU_INVALID_PARAMETER) {
        return fail("a Bcl below (43) was accepted", &err);
    }
    pneu_out("C example on ");
    pneu_out(PNEU_PLATFORM);
    pneu_out(": refused as it should: ");
    pneu_out((const char *)err.message);
    pneu_out("\n");
    PneuMeasurement m0 = measurement(0, 0);
    PneuReference r0 = {0};
    PneuServoOutput o0;
    if (pneu_servo_step(&servo, &m0, &r0, &o0) != PNEU_NOT_INITIALISED) {
        return fail("a failed init left a usable servo", &err);
    }
    if (pneu_servo_init(&servo, &bp, pressures, np, voltages, nu, flows, neutral, &err) != PNEU_OK) return fail("pneu_servo_init", &err);

    PneuPredictiveParams pp;
    pneu_predictive_params_default(&pp);
    if (pneu_predictive_init(&predictive, &pp, &err) != PNEU_OK) return fail("pneu_predictive_init", &err);
    if (pneu_predictive_set_tuning(&predictive, 15e3f, 5e-3f, &err) != PNEU_OK) return fail("predictive tuning", &err);
    PneuPidSpringParams sp;
    pneu_pid_spring_params_default(&sp);
    if (pneu_pid_spring_init(&pid, &sp, &err) != PNEU_OK) return fail("pneu_pid_spring_init", &err);
    if (pneu_pid_spring_set_tuning(&pid, 15e3f, 5e-3f, &err) != PNEU_OK) return fail("pid tuning", &err);

    digest_t d[3] = {{0xcbf29ce484222325ull}, {0xcbf29ce484222325ull}, {0xcbf29ce484222325ull}};
    for (unsigned k = 0; k < SAMPLES; k++) {
        if (k == 500 && pneu_servo_set_tuning(&servo, 1e6f, PNEU_BCL_MINIMUM, &err) != PNEU_OK) return fail("servo tuning", &err);
        PneuReference r = {0};
        r.position_m = (k / 250) % 2 == 1 ? 0.002f : 0.0f;
        r.stiffness_n_per_m = 3e5f;
        PneuMeasurement m = measurement(k, 0);
        PneuServoOutput o;
        if (pneu_servo_step(&servo, &m, &r, &o) != PNEU_OK) return fail("pneu_servo_step", &err);
        push_f32(&d[0], o.voltage_p_v);
        push_f32(&d[0], o.voltage_n_v);
        push_f32(&d[0], o.qm_p_kg_s);
        push_f32(&d[0], o.qm_n_kg_s);
        push(&d[0], o.fault);

        PneuMeasurement ms = measurement(k, 1);
        PneuPredictiveOutput p;
        if (pneu_predictive_step(&predictive, &ms, &p) != PNEU_OK) return fail("pneu_predictive_step", &err);
        push(&d[1], (uint32_t)(int32_t)p.valve_a);
        push(&d[1], (uint32_t)(int32_t)p.valve_b);
        push_f32(&d[1], p.predicted_pressure_a_pa);
        push_f32(&d[1], p.predicted_pressure_b_pa);
        push(&d[1], p.fault);

        PneuPidSpringOutput q;
        if (pneu_pid_spring_step(&pid, &ms, &q) != PNEU_OK) return fail("pneu_pid_spring_step", &err);
        push_f32(&d[2], q.command);
        push_f32(&d[2], q.voltage_v);
        push(&d[2], q.fault);
    }
    int ok = check("servo", d[0].h, PNEU_EXPECTED_SERVO);
    ok &= check("predictive", d[1].h, PNEU_EXPECTED_PREDICTIVE);
    ok &= check("pid spring", d[2].h, PNEU_EXPECTED_PID_SPRING);
    return ok ? 0 : 1;
}

/* The flash the C interface costs a firmware: size_probe (the servo controller initialised
 * from a caller table and stepped on volatile inputs) minus size_baseline (the same without
 * pneu), measured by firmware/run. pneu_table.h is the default table as a C array (cargo run
 * -p pneu-c --example table_header), what a firmware would hold in flash. */
#include "platform.h"
#include "pneu.h"

#ifdef PNEU_PROBE
#include "pneu_table.h"
static PneuServo servo;
#endif

volatile float sink;
volatile float input = 0.001f;

int pneu_demo(void) {
#ifdef PNEU_PROBE
    PneuBacksteppingParams p;
    PneuError err;
    pneu_backstepping_params_default(&p);
    if (pneu_servo_init(&servo, &p, TABLE, TABLE_NP, TABLE + TABLE_NP, TABLE_NU, TABLE + TABLE_NP + TABLE_NU, 5.0f, &err)) {
        pneu_out((const char *)err.message);
        return 1;
    }
    for (int k = 0; k < 100; k++) {
        PneuMeasurement m = {input, 0.0f, 4e5f, 4e5f};
        PneuReference r = {0};
        r.stiffness_n_per_m = 3e5f;
        PneuServoOutput o;
        pneu_servo_step(&servo, &m, &r, &o);
        sink = o.voltage_p_v;
    }
#else
    sink = input;
#endif
    return 0;
}

//! The world probes the banks every physics step only where a vessel may be touching one: a
//! world with one physics step per control period (which probes them every step) and the same
//! world with ten (which skips the probes the travelled-distance bound proves unneeded) sail the
//! same commands to the same end, bit for bit, also when the ASV runs aground.

use asv_sim::scenario::Scenario;
use asv_sim::world::World;
use proptest::prelude::*;

fn world(river_seed: u64, control_dt: f64, current: f64) -> World {
    let spec = serde_json::json!({
        "river": {"kind": "generated", "seed": river_seed, "length": 1200.0, "width_min": 40.0,
                  "width_max": 90.0},
        "current": {"max_speed": current},
        "asv": {"station": 50.0},
        "obstacles": [{"station": 400.0, "offset": 3.0, "radius": 4.0}],
        "sim": {"control_dt": control_dt, "max_time": 500.0},
    });
    serde_json::from_value::<Scenario>(spec).unwrap().build().unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn skipped_bank_probes_change_nothing(
        river_seed in 0u64..1000,
        current in 0.0f64..0.8,
        weave in 0.0f64..0.6,
        period in 5.0f64..60.0,
    ) {
        let mut coarse = world(river_seed, 1.0, current);
        let mut fine = world(river_seed, 0.1, current);
        let start = coarse.asv().state.psi;
        for k in 0.. {
            // A weave about the start heading: sooner or later, on most draws, into a bank.
            let cmd = start + weave * (k as f64 * std::f64::consts::TAU / period).sin();
            let end = coarse.step(cmd).unwrap();
            let mut fine_end = None;
            for _ in 0..10 {
                fine_end = fine.step(cmd).unwrap();
                if fine_end.is_some() {
                    break;
                }
            }
            prop_assert_eq!(end, fine_end);
            prop_assert_eq!(coarse.time().to_bits(), fine.time().to_bits());
            prop_assert_eq!(coarse.asv().state, fine.asv().state);
            prop_assert_eq!(coarse.asv_probe(), fine.asv_probe());
            if end.is_some() {
                break;
            }
        }
    }
}

//! A digest of everything a batch computes over a fixed run, to show that a change to the core
//! left every result the same, bit for bit: build it before and after, run both and compare.
//!
//! `cargo run --release -p asv-sim --example digest -- [N] [STEPS]` steps N environments of the
//! default random scenario (obstacles, target ships of every kind, currents) for STEPS steps,
//! once with the COLREGs-APF expert's actions and nine rays, once with a weave that runs many
//! episodes aground, and prints a 64-bit FNV-1a digest of every observation, reward, reward term,
//! flag and finished episode's metrics (as JSON) of each run.

mod common;

use asv_sim::planners::Method;

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn run(n: usize, steps: usize, expert: bool) -> u64 {
    let (mut batch, mut out) = common::default_random_batch(n, if expert { 9 } else { 0 }, 7);
    let d = batch.observation_size();
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let mut actions = vec![0.0; n];
    for k in 0..steps {
        if expert {
            batch.expert_actions(Method::ColregApf, &mut actions).expect("expert");
        } else {
            for (i, a) in actions.iter_mut().enumerate() {
                *a = 0.6 * ((k as f64 + 3.0 * i as f64) * 0.05).sin();
            }
        }
        out.step(&mut batch, &actions).expect("step");
        out.obs.iter().for_each(|x| h.bytes(&x.to_le_bytes()));
        out.rewards
            .iter()
            .chain(&out.terms)
            .for_each(|x| h.bytes(&x.to_le_bytes()));
        out.terminated
            .iter()
            .chain(&out.truncated)
            .for_each(|&b| h.bytes(&[u8::from(b)]));
        for i in 0..n {
            if let Some(m) = batch.final_metrics(i) {
                h.bytes(serde_json::to_string(m).expect("metrics as JSON").as_bytes());
                out.final_obs[i * d..(i + 1) * d]
                    .iter()
                    .for_each(|x| h.bytes(&x.to_le_bytes()));
            }
        }
    }
    h.0
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(256, |a| a.parse().expect("N"));
    let steps: usize = args.get(2).map_or(1500, |a| a.parse().expect("STEPS"));
    println!("expert, 9 rays: {:016x}", run(n, steps, true));
    println!("weave, no rays: {:016x}", run(n, steps, false));
}

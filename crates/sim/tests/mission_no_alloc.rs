//! The mission step allocates nothing: between two ticks of a running mission (kinematic and
//! controlled), the loop allocates only at ticks where something happened (an event: a
//! re-plan, a discovery) or a closed-loop log row is kept (a counting global allocator, in its
//! own test binary).

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_lie::testing::{CountingAllocator, set_counting, thread_allocations};
use modex_sim::mission::{MissionEvent, MissionObserver, MissionStep};
use std::path::Path;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Records the allocations made since the previous tick, and whether an event came between.
#[derive(Default)]
struct Probe {
    last: usize,
    event_since: bool,
    quiet_ticks: usize,
    quiet_allocations: Vec<(u64, usize)>,
}

impl MissionObserver for Probe {
    fn step(&mut self, s: &MissionStep<'_>) {
        let now = thread_allocations();
        let made = now - self.last;
        if !self.event_since && s.tick > 2 {
            self.quiet_ticks += 1;
            if made > 0 {
                self.quiet_allocations.push((s.tick, made));
            }
        }
        self.event_since = false;
        // The probe's own bookkeeping above may grow its Vec: start after it.
        self.last = thread_allocations();
    }
    fn event(&mut self, _e: &MissionEvent) {
        self.event_since = true;
    }
}

#[test]
fn mission_ticks_do_not_allocate() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/case-study.toml");
    let file = modex_sim::load_mission_file(&path).unwrap();
    let mut controlled = file.missions[0].clone();
    controlled.duration = 0.2;
    if let Some(c) = controlled.control.as_mut() {
        c.keep_robust_series = false;
        c.log_every = 0;
    }
    let kinematic = modex_sim::Mission {
        control: None,
        duration: 4.0,
        ..controlled.clone()
    };
    for mission in [&kinematic, &controlled] {
        let mut probe = Probe::default();
        set_counting(true);
        probe.last = thread_allocations();
        let run = modex_sim::run_mission(mission, &mut probe);
        set_counting(false);
        run.unwrap();
        assert!(probe.quiet_ticks > 150, "{} quiet ticks", probe.quiet_ticks);
        assert!(
            probe.quiet_allocations.is_empty(),
            "{}: allocations at quiet ticks (tick, count): {:?}",
            mission
                .control
                .as_ref()
                .map_or("kinematic", |c| c.label.as_str()),
            &probe.quiet_allocations[..probe.quiet_allocations.len().min(10)]
        );
    }
}

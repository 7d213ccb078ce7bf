//! FK and the Jacobians allocate nothing once `Data` exists (a counting global allocator,
//! in its own test binary so no other test's allocations interfere).

use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene, link_obstacle_distances};
use modex_kinematics::{
    Model, forward_kinematics, jacobian_body, jacobian_point, jacobian_space, jacobian_tip,
    tool_pose,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
}

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ACTIVE.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: forwarding the caller's layout to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr was allocated by System with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ACTIVE.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<F: FnMut()>(mut f: F) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    ACTIVE.with(|a| a.set(true));
    f();
    ACTIVE.with(|a| a.set(false));
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

#[test]
fn kinematics_hot_paths_do_not_allocate() {
    // The counter works: a Vec allocates.
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    for desc in [defaults::dissertation_7dof(), defaults::hyper_chain(33)] {
        let model = Model::from_description(&desc).unwrap();
        let mut data = model.create_data();
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.01 * i as f64).collect();
        let scene = Scene {
            obstacles: vec![Obstacle::ball("o", glam::DVec3::new(0.05, 0.0, 0.3), 0.01).unwrap()],
        };
        let mut distances = Vec::with_capacity(model.capsules.len());
        let n = count(|| {
            for _ in 0..10 {
                forward_kinematics(&model, &mut data, &q).unwrap();
                std::hint::black_box(tool_pose(&model, &q).unwrap());
                jacobian_space(&model, &mut data, &q).unwrap();
                jacobian_body(&model, &mut data, &q).unwrap();
                jacobian_tip(&model, &mut data, &q).unwrap();
                jacobian_point(&model, &mut data, 3, glam::DVec3::new(0.0, 0.01, 0.2)).unwrap();
                link_obstacle_distances(&model, &data, &scene, &mut distances).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in the hot path", model.name);
    }
}

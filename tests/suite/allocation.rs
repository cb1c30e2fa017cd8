//! The hot path allocates nothing: once a thread's scratch has grown to what a model needs,
//! tracing the same rays again asks the allocator for nothing, interpreted or compiled.

use nlcsg::model::Model;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting this thread's allocations.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|a| a.get())
}

/// First hits and shadow tests of a 40 × 30 grid of the scene's camera rays, on this thread.
fn trace(model: &dyn Model, camera: &nlcsg::camera::Camera, cx: &mut nlcsg::Scratch) -> usize {
    let rays = camera.rays(40, 30).unwrap();
    let mut hits = 0;
    for j in 0..30 {
        for i in 0..40 {
            let ray = rays.ray((i as f64 + 0.5) / 40.0, (j as f64 + 0.5) / 30.0);
            if let Some(h) = model.intersect(&ray, 1e-9, f64::INFINITY, cx) {
                hits += 1;
                let p = ray.at(h.t);
                let up = nlcsg::ray::Ray::new(p, nlcsg::glam::DVec3::new(0.3, 1.0, 0.2));
                model.occluded(&up, 1e-6, f64::INFINITY, cx);
            }
        }
    }
    hits
}

/// Traces `model` twice with one scratch: the second time must not allocate.
fn allocates_nothing(name: &str, how: &str, model: &dyn Model, camera: &nlcsg::camera::Camera) {
    let mut cx = model.scratch();
    let hits = trace(model, camera, &mut cx);
    assert!(
        hits > 40,
        "{name} {how}: {hits} hits: the rays miss the model"
    );
    let before = allocations();
    trace(model, camera, &mut cx);
    let n = allocations() - before;
    assert_eq!(
        n, 0,
        "{name} {how}: {n} allocations tracing the same rays again"
    );
}

#[test]
fn tracing_allocates_nothing_once_the_scratch_has_grown() {
    // Every built-in, and Figures 6 and 7 (tapered rays in closed form); among them the palms,
    // with a C-node of 8 assignments at each palm (its parameters: a `SmallVec` of 4 spilled
    // there), `repeat`s, bends and twists (curved rays) and materials varied by `hash` (their
    // checks formatted a message for every value that passed).
    let cases: [(&str, &[(&str, f64)]); 10] = [
        ("palms", &[]),
        ("sierpinski", &[("taper", 0.4)]),
        ("sierpinski", &[("taper_all", 0.5)]),
        ("menger", &[("depth", 3.0)]),
        ("twig", &[]),
        ("twisted_column", &[]),
        ("bent_column", &[]),
        ("palm", &[]),
        ("fence", &[]),
        ("conifer", &[]),
    ];
    for (name, overrides) in cases {
        let m = nlcsg::models::find(name).unwrap();
        let graph = (m.graph)();
        let defines: Vec<(String, f64)> =
            overrides.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        let interpreted = nlcsg::Interpreter::with_overrides(&graph, &defines).unwrap();
        let compiled = (m.compiled)(&defines, nlcsg::prepared::Options::default()).unwrap();
        let camera = (m.scene)().camera;
        allocates_nothing(name, "interpreted", &interpreted, &camera);
        allocates_nothing(name, "compiled", &*compiled, &camera);
    }
}

#[test]
fn the_natural_twins_allocate_nothing_either() {
    // Written the natural way: recursions through unions (chains' hierarchies) and nested
    // curved T-nodes, interpreted as model files are.
    for name in ["conifer", "fence"] {
        let path = format!("models/files/natural/{name}.nlcsg");
        let file = nlcsg::model_file::load(std::path::Path::new(&path), None).unwrap();
        let model =
            nlcsg::Interpreter::new(&file.graph, &file.graph.values_with(&[]).unwrap()).unwrap();
        let camera = nlcsg::scene::Scene::framing(&model.bounds())
            .with(&file.scene)
            .camera;
        allocates_nothing(name, "as a file", &model, &camera);
    }
}

#[test]
fn unions_wider_than_a_few_allocate_nothing_either() {
    // 35 children a level through 40 levels (a chain), and 40 children holding a difference
    // of 34: a union's scratch for more than 24 children went to the heap at every visit.
    for name in ["wide_chain", "wide"] {
        let path = format!("tests/data/{name}.nlcsg");
        let file = nlcsg::model_file::load(std::path::Path::new(&path), None).unwrap();
        let values = file.graph.values_with(&[]).unwrap();
        let model = nlcsg::Interpreter::new(&file.graph, &values).unwrap();
        let camera = nlcsg::scene::Scene::framing(&model.bounds())
            .with(&file.scene)
            .camera;
        allocates_nothing(name, "as a file", &model, &camera);
    }
}

//! Fuzzes the model-file loader with arbitrary bytes (seed it with real model files, e.g.
//! `cpgmotion demo` writes out/demo_walk.model.json). Properties:
//! - `Model::from_json` never panics, hangs or exhausts memory;
//! - a refusal is one line;
//! - an accepted model saves to text that loads back to the same model and the same bytes;
//! - an accepted model's skeleton writes as BVH (a take of it) that reads back with the
//!   same joint names.
#![no_main]

use cpgmotion_core::mocap::bvh;
use cpgmotion_core::model::Model;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Model::from_json(text) {
        Err(e) => {
            let message = e.to_string();
            assert!(!message.is_empty() && !message.contains(['\n', '\r']), "not one line: {message:?}");
        }
        Ok(model) => {
            let saved = model.to_json();
            let again = Model::from_json(&saved).unwrap_or_else(|e| panic!("saved model does not load: {e}"));
            assert_eq!(again, model, "model changed by save-then-load");
            assert_eq!(again.to_json(), saved, "saving again changed the bytes");
            let _ = model.cycle_outputs();
            let mut take = String::new();
            bvh::Writer::new(&model.skeleton).header(0, 1.0 / 60.0, &mut take);
            let read = bvh::read(take.as_bytes()).unwrap_or_else(|e| panic!("its take does not read: {e}"));
            let names =
                |s: &cpgmotion_core::mocap::Skeleton| s.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
            assert_eq!(names(&read.skeleton), names(&model.skeleton), "joint names changed in a take");
        }
    }
});

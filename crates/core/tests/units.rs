//! The length unit guessed from the legs, on every real capture: CMU's skeletons in their
//! unit, the Daz-friendly export in centimetres.

use cpgmotion_core::mocap::bvh;
use cpgmotion_core::mocap::roles::assign_roles;
use cpgmotion_core::mocap::units::guess_length_unit;

mod support;

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn every_capture_is_found_in_its_unit() {
    let clips = support::bvh_files(&support::mocap_dir());
    assert!(clips.len() >= 20, "{} clips", clips.len());
    for path in clips {
        let motion = bvh::read(&std::fs::read(&path).unwrap()).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let expected = if name.contains("dazfriendly") { ("cm", 0.01) } else { ("cmu", 0.056444) };
        let unit = guess_length_unit(&motion.skeleton, &assign_roles(&motion))
            .unwrap_or_else(|| panic!("{name}: no unit guessed"));
        assert_eq!((unit.name, unit.metres), expected, "{name}: legs of {} units", unit.leg);
        let leg = unit.leg * unit.metres;
        assert!((0.7..0.95).contains(&leg), "{name}: thigh and shin {leg} m");
    }
}

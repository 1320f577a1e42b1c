//! The C ABI's errors: codes and messages, never a panic across it.

use std::ffi::{CStr, CString};

use aerate_capi::*;

fn last() -> String {
    // SAFETY: a NUL-terminated string owned by this thread.
    unsafe { CStr::from_ptr(aerate_last_error()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn bad_names_kinds_and_ranges_are_errors_that_name_the_parameter() {
    let p = aerate_params_new(0.02);
    assert!(!p.is_null());
    let name = |s: &str| CString::new(s).unwrap();
    unsafe {
        assert_eq!(
            aerate_params_set_number(p, name("cel_size").as_ptr(), 0.1),
            AerateStatus::InvalidParameter
        );
        assert!(last().contains("did you mean `cell_size`"), "{}", last());
        assert_eq!(
            aerate_params_set_flag(p, name("cell_size").as_ptr(), true),
            AerateStatus::InvalidParameter
        );
        assert!(last().contains("`cell_size` takes a number"), "{}", last());
        assert_eq!(
            aerate_params_set_text(p, name("emission").as_ptr(), name("papper").as_ptr()),
            AerateStatus::InvalidParameter
        );
        assert!(last().contains("trapped, paper"), "{}", last());
        assert_eq!(
            aerate_params_set_number(p, name("seed").as_ptr(), -1.0),
            AerateStatus::InvalidParameter
        );
        // Accepted by kind, refused by range when the simulation is made.
        assert_eq!(
            aerate_params_set_number(p, name("cell_size").as_ptr(), -0.5),
            AerateStatus::Ok
        );
        let mut sim = std::ptr::null_mut();
        assert_eq!(aerate_sim_new(p, &mut sim), AerateStatus::InvalidParameter);
        assert!(sim.is_null());
        assert!(last().contains("cell_size"), "{}", last());
        aerate_params_free(p);
    }
}

#[test]
fn null_handles_and_bad_steps_are_errors_and_leave_the_simulation_usable() {
    unsafe {
        let mut sim = std::ptr::null_mut();
        assert_eq!(
            aerate_sim_new(std::ptr::null(), &mut sim),
            AerateStatus::NullArgument
        );
        assert_eq!(
            aerate_sim_step(
                std::ptr::null_mut(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                0.04,
                std::ptr::null_mut()
            ),
            AerateStatus::NullArgument
        );
        assert!(aerate_params_new(-1.0).is_null());
        assert!(last().contains("spacing"), "{}", last());
        let p = aerate_params_new(0.02);
        assert_eq!(aerate_sim_new(p, &mut sim), AerateStatus::Ok);
        aerate_params_free(p);
        let water = [0.1f32, 0.1, 0.1];
        for dt in [-1.0, f32::NAN, 1e9] {
            assert_eq!(
                aerate_sim_step(
                    sim,
                    water.as_ptr(),
                    water.as_ptr(),
                    1,
                    dt,
                    std::ptr::null_mut()
                ),
                AerateStatus::InvalidStep,
                "dt {dt}"
            );
        }
        assert_eq!(
            aerate_sim_step(
                sim,
                water.as_ptr(),
                std::ptr::null(),
                1,
                0.04,
                std::ptr::null_mut()
            ),
            AerateStatus::NullArgument
        );
        let mut st = AerateStepStats::default();
        assert_eq!(
            aerate_sim_step(sim, water.as_ptr(), water.as_ptr(), 1, 0.04, &mut st),
            AerateStatus::Ok
        );
        assert_eq!(st.frame, 0, "the refused steps did not count");
        assert_eq!(aerate_sim_bubble_count(sim), 0);
        assert!(aerate_sim_bubble_count(std::ptr::null()) == 0);
        aerate_sim_free(sim);
        aerate_sim_free(std::ptr::null_mut());
        aerate_params_free(std::ptr::null_mut());
    }
}

//! Instantiates, steps and frees FMI 2.0 and FMI 3.0 instances (alternately) through
//! the C APIs in a loop, for valgrind: `valgrind --leak-check=full --error-exitcode=1
//! target/release/examples/fmi_loop 10000` (tests/run_all.sh runs it).

use std::ffi::CString;

use walker3d::variables::{table, token, value_reference};
use walker3d_fmu::fmi2::*;
use walker3d_fmu::fmi3::*;

/// One FMI 2.0 instance's life; every tenth also saves, serializes and restores its
/// state. Returns Fz at the end.
unsafe fn fmi2_life(i: usize, name: &CString, guid: &CString, fz: u32) -> f64 {
    let callbacks = Fmi2CallbackFunctions::silent();
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(fmi2ExitInitializationMode(c), FMI2_OK);
        let mut t = 0.0;
        for _ in 0..5 {
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), FMI2_OK);
            t += 1e-3;
        }
        if i.is_multiple_of(10) {
            let mut state: Fmi2FmuState = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), FMI2_OK);
            let mut size = 0;
            assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), FMI2_OK);
            let mut bytes = vec![0; size];
            assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), FMI2_OK);
            assert_eq!(
                fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut state),
                FMI2_OK
            );
            assert_eq!(fmi2SetFMUstate(c, state), FMI2_OK);
            assert_eq!(fmi2FreeFMUstate(c, &mut state), FMI2_OK);
        }
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, &fz, 1, &mut x), FMI2_OK);
        assert_eq!(fmi2Terminate(c), FMI2_OK);
        fmi2FreeInstance(c);
        x
    }
}

/// The same life through FMI 3.0.
unsafe fn fmi3_life(i: usize, name: &CString, token: &CString, fz: u32) -> f64 {
    const OK: Fmi3Status = 0;
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            1,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null(),
        );
        assert!(!c.is_null());
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        let (mut event, mut terminate, mut early, mut last) = (0, 0, 0, 0.0);
        let mut t = 0.0;
        for _ in 0..5 {
            let status = fmi3DoStep(c, t, 1e-3, 1, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!((status, terminate, early), (OK, 0, 0));
            t += 1e-3;
        }
        if i % 10 == 1 {
            let mut state: Fmi3FmuState = std::ptr::null_mut();
            assert_eq!(fmi3GetFMUState(c, &mut state), OK);
            let mut size = 0;
            assert_eq!(fmi3SerializedFMUStateSize(c, state, &mut size), OK);
            let mut bytes = vec![0; size];
            assert_eq!(fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size), OK);
            assert_eq!(fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut state), OK);
            assert_eq!(fmi3SetFMUState(c, state), OK);
            assert_eq!(fmi3FreeFMUState(c, &mut state), OK);
        }
        let mut x = 0.0;
        assert_eq!(fmi3GetFloat64(c, &fz, 1, &mut x, 1), OK);
        assert_eq!(fmi3Terminate(c), OK);
        fmi3FreeInstance(c);
        x
    }
}

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .map_or(100, |a| a.parse().expect("a count"));
    let name = CString::new("loop").expect("no NUL");
    let guid = CString::new(token(table())).expect("no NUL");
    let fz = value_reference("Fz").expect("Fz");
    let mut first = None;
    for i in 0..count {
        let fz = unsafe {
            if i % 2 == 0 {
                fmi2_life(i, &name, &guid, fz)
            } else {
                fmi3_life(i, &name, &guid, fz)
            }
        };
        // Every instance, of either version, walks the same 5 ms.
        assert_eq!(*first.get_or_insert(fz), fz, "instance {i}");
    }
    println!(
        "{count} instances, FMI 2.0 and 3.0 alternately: Fz {:.3} N after 5 ms in each",
        first.unwrap_or_default()
    );
}

//! Instantiates, steps and frees FMI 2.0 instances through the C API in a loop, for
//! valgrind: `valgrind --leak-check=full --error-exitcode=1
//! target/release/examples/fmi2_loop 10000` (tests/run_all.sh runs it).

use std::ffi::CString;

use walker3d::fmi::fmi2::*;
use walker3d::fmi::variables::{table, token};

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .map_or(100, |a| a.parse().expect("a count"));
    let name = CString::new("loop").expect("no NUL");
    let guid = CString::new(token(&table())).expect("no NUL");
    let callbacks = Fmi2CallbackFunctions::silent();
    let fz = table()
        .iter()
        .find(|v| v.name == "Fz")
        .expect("Fz")
        .value_reference;
    let mut total = 0.0;
    for i in 0..count {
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
            // Every tenth instance also saves, serializes and restores its state.
            if i % 10 == 0 {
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
            total += x;
            assert_eq!(fmi2Terminate(c), FMI2_OK);
            fmi2FreeInstance(c);
        }
    }
    println!("{count} instances, mean Fz {:.3} N", total / count as f64);
}

//! The FMI 2.0 Co-Simulation C API: thin `extern "C"` wrappers over [`Instance`].
//! Every function checks its pointers, catches panics at the boundary and turns a
//! failure into a status and a logged message; none can take the host down.
//! The C types are defined here (the FMI 2.0 headers' `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h`), so the FMU's own build needs no bindgen.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::fmi::instance::{FmiError, Instance, InstanceState, Mode};
use crate::fmi::variables::{table, token};

pub type Fmi2Component = *mut c_void;
pub type Fmi2ComponentEnvironment = *mut c_void;
pub type Fmi2FmuState = *mut c_void;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Real = f64;
pub type Fmi2Integer = c_int;
pub type Fmi2Boolean = c_int;
pub type Fmi2String = *const c_char;
pub type Fmi2Byte = c_char;
pub type Fmi2Status = c_int;

pub const FMI2_OK: Fmi2Status = 0;
pub const FMI2_WARNING: Fmi2Status = 1;
pub const FMI2_DISCARD: Fmi2Status = 2;
pub const FMI2_ERROR: Fmi2Status = 3;
pub const FMI2_FATAL: Fmi2Status = 4;
const FMI2_CO_SIMULATION: c_int = 1;

pub type Fmi2Logger =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Option<Fmi2Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    pub component_environment: Fmi2ComponentEnvironment,
}

impl Fmi2CallbackFunctions {
    /// No logger and no memory callbacks (the FMU uses none of the latter).
    pub fn silent() -> Self {
        Self {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }
    }
}

/// What an FMI 2.0 component is: the instance and how to talk to its host.
struct Component {
    name: CString,
    logger: Option<Fmi2Logger>,
    environment: Fmi2ComponentEnvironment,
    logging_on: bool,
    instance: Instance,
    /// Set when a step ended the walk: fmi2GetBooleanStatus(fmi2Terminated).
    terminated: bool,
}

impl Component {
    fn log(&self, status: Fmi2Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        if !self.logging_on && status < FMI2_ERROR {
            return;
        }
        let category = CString::new(category).unwrap_or_default();
        // The message is the format, with no arguments (hosts that cannot read C
        // varargs, as Python's ctypes, see it whole); '%' is escaped for the hosts
        // that format it.
        let message = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                message.as_ptr(),
            );
        }
    }

    fn fail(&self, error: &FmiError) -> Fmi2Status {
        self.log(FMI2_ERROR, "logStatusError", &error.to_string());
        FMI2_ERROR
    }
}

/// Runs `body` on the component behind `c`, catching panics; a null component is an
/// error (there is no one to tell).
unsafe fn with(c: Fmi2Component, body: impl FnOnce(&mut Component) -> Fmi2Status) -> Fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    let component = unsafe { &mut *(c as *mut Component) };
    match catch_unwind(AssertUnwindSafe(|| body(component))) {
        Ok(status) => status,
        Err(_) => {
            component.log(
                FMI2_ERROR,
                "logStatusError",
                "internal error (a panic was caught at the FMI boundary)",
            );
            FMI2_ERROR
        }
    }
}

fn status(component: &Component, result: Result<(), FmiError>) -> Fmi2Status {
    match result {
        Ok(()) => FMI2_OK,
        Err(e) => component.fail(&e),
    }
}

unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

const PLATFORM: &CStr = c"default";
const VERSION: &CStr = c"2.0";

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    PLATFORM.as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    _resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(|| {
        let functions = unsafe { functions.as_ref() }?;
        let name = if instance_name.is_null() {
            CString::new("walker3d").expect("no NUL")
        } else {
            unsafe { CStr::from_ptr(instance_name) }.to_owned()
        };
        let component = Component {
            name,
            logger: functions.logger,
            environment: functions.component_environment,
            logging_on: logging_on != 0,
            instance: Instance::new(),
            terminated: false,
        };
        if fmu_type != FMI2_CO_SIMULATION {
            component.log(
                FMI2_ERROR,
                "logStatusError",
                "this FMU supports Co-Simulation only",
            );
            return None;
        }
        let expected = token(&table());
        let given = (!guid.is_null()).then(|| unsafe { CStr::from_ptr(guid) }.to_string_lossy().into_owned());
        if given.as_deref() != Some(expected.as_str()) {
            component.log(
                FMI2_ERROR,
                "logStatusError",
                &format!(
                    "the GUID {given:?} is not this binary's {expected}: the modelDescription.xml is stale"
                ),
            );
            return None;
        }
        Some(Box::into_raw(Box::new(component)) as Fmi2Component)
    });
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if !c.is_null() {
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Component) }));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    _n: usize,
    _categories: *const Fmi2String,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            c.logging_on = logging_on != 0;
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    _stop_time_defined: Fmi2Boolean,
    _stop_time: Fmi2Real,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            if c.instance.mode() != Mode::Instantiated {
                return c.fail(&FmiError::WrongMode {
                    call: "fmi2SetupExperiment",
                    mode: c.instance.mode(),
                });
            }
            // The start time takes effect at fmi2EnterInitializationMode.
            c.instance.set_experiment_start(start_time);
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let start = c.instance.experiment_start();
            let r = c.instance.enter_initialization(start);
            status(c, r)
        })
    }
}

/// The calls that are one instance method and its status.
macro_rules! lifecycle {
    ($($name:ident => $method:ident;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: Fmi2Component) -> Fmi2Status {
                unsafe {
                    with(c, |c| {
                        let r = c.instance.$method();
                        status(c, r)
                    })
                }
            }
        )*
    };
}

lifecycle! {
    fmi2ExitInitializationMode => exit_initialization;
    fmi2Terminate => terminate;
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            c.instance.reset();
            c.terminated = false;
            FMI2_OK
        })
    }
}

macro_rules! getter {
    ($name:ident, $t:ty, $get:ident, $convert:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            values: *mut $t,
        ) -> Fmi2Status {
            unsafe {
                with(c, |c| {
                    let (Some(vr), Some(values)) = (slice(vr, n), slice_mut(values, n)) else {
                        return c.fail(&FmiError::Time("a null array was passed".into()));
                    };
                    for (r, v) in vr.iter().zip(values.iter_mut()) {
                        match c.instance.$get(*r) {
                            Ok(x) => *v = $convert(x),
                            Err(e) => return c.fail(&e),
                        }
                    }
                    FMI2_OK
                })
            }
        }
    };
}

getter!(fmi2GetReal, Fmi2Real, get_real, |x: f64| x);
getter!(
    fmi2GetInteger,
    Fmi2Integer,
    get_integer,
    |x: i64| x.clamp(c_int::MIN as i64, c_int::MAX as i64) as c_int
);
getter!(fmi2GetBoolean, Fmi2Boolean, get_boolean, |x: bool| c_int::from(x));

macro_rules! setter {
    ($name:ident, $t:ty, $set:ident, $convert:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            n: usize,
            values: *const $t,
        ) -> Fmi2Status {
            unsafe {
                with(c, |c| {
                    let (Some(vr), Some(values)) = (slice(vr, n), slice(values, n)) else {
                        return c.fail(&FmiError::Time("a null array was passed".into()));
                    };
                    for (r, v) in vr.iter().zip(values) {
                        if let Err(e) = c.instance.$set(*r, $convert(*v)) {
                            return c.fail(&e);
                        }
                    }
                    FMI2_OK
                })
            }
        }
    };
}

setter!(fmi2SetReal, Fmi2Real, set_real, |x: f64| x);
setter!(fmi2SetBoolean, Fmi2Boolean, set_boolean, |x: c_int| x != 0);

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    _values: *const Fmi2Integer,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            if n == 0 {
                return FMI2_OK;
            }
            let first = slice(vr, n).and_then(|v| v.first().copied()).unwrap_or(0);
            c.fail(&FmiError::UnknownReference(first))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    _values: *mut Fmi2String,
) -> Fmi2Status {
    unsafe { no_strings(c, vr, n) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    _values: *const Fmi2String,
) -> Fmi2Status {
    unsafe { no_strings(c, vr, n) }
}

/// The FMU has no string variables: any reference is unknown.
unsafe fn no_strings(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            if n == 0 {
                return FMI2_OK;
            }
            let first = slice(vr, n).and_then(|v| v.first().copied()).unwrap_or(0);
            c.fail(&FmiError::UnknownReference(first))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let Some(slot) = state.as_mut() else {
                return c.fail(&FmiError::Time(
                    "fmi2GetFMUstate needs a place for the state".into(),
                ));
            };
            let saved = c.instance.state();
            if slot.is_null() {
                *slot = Box::into_raw(Box::new(saved)) as Fmi2FmuState;
            } else {
                // The host passes a state it had from us: overwrite it.
                *(*slot as *mut InstanceState) = saved;
            }
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let Some(saved) = (state as *const InstanceState).as_ref() else {
                return c.fail(&FmiError::BadState("fmi2SetFMUstate was given no state".into()));
            };
            let r = c.instance.set_state(saved);
            status(c, r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    unsafe {
        with(c, |_| {
            if let Some(slot) = state.as_mut() {
                if !slot.is_null() {
                    drop(Box::from_raw(*slot as *mut InstanceState));
                    *slot = std::ptr::null_mut();
                }
            }
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let (Some(saved), Some(size)) = ((state as *const InstanceState).as_ref(), size.as_mut()) else {
                return c.fail(&FmiError::BadState("a null state or size".into()));
            };
            *size = saved.to_bytes().len();
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let Some(saved) = (state as *const InstanceState).as_ref() else {
                return c.fail(&FmiError::BadState("no state to serialize".into()));
            };
            let data = saved.to_bytes();
            let Some(out) = slice_mut(bytes as *mut u8, size).filter(|o| o.len() == data.len()) else {
                return c.fail(&FmiError::BadState(format!(
                    "the buffer must hold {} bytes, not {size}",
                    data.len()
                )));
            };
            out.copy_from_slice(&data);
            FMI2_OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    unsafe {
        with(c, |c| {
            let (Some(data), Some(slot)) = (slice(bytes as *const u8, size), state.as_mut()) else {
                return c.fail(&FmiError::BadState("a null buffer or state".into()));
            };
            match InstanceState::from_bytes(data) {
                Ok(saved) => {
                    if slot.is_null() {
                        *slot = Box::into_raw(Box::new(saved)) as Fmi2FmuState;
                    } else {
                        *(*slot as *mut InstanceState) = saved;
                    }
                    FMI2_OK
                }
                Err(e) => c.fail(&e),
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current: Fmi2Real,
    step: Fmi2Real,
    _no_set_prior_state: Fmi2Boolean,
) -> Fmi2Status {
    unsafe {
        with(c, |c| match c.instance.do_step(current, step) {
            Ok(()) => FMI2_OK,
            Err(e) => {
                if c.instance.mode() == Mode::Failed {
                    // The walk ended (a fall): the simulation cannot go on.
                    c.terminated = true;
                    c.log(FMI2_DISCARD, "logStatusError", &e.to_string());
                    FMI2_DISCARD
                } else {
                    c.fail(&e)
                }
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    const FMI2_TERMINATED: c_int = 2;
    unsafe {
        with(c, |c| {
            let Some(value) = value.as_mut() else {
                return FMI2_ERROR;
            };
            if kind == FMI2_TERMINATED {
                *value = c_int::from(c.terminated);
                FMI2_OK
            } else {
                FMI2_DISCARD
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    const FMI2_LAST_SUCCESSFUL_TIME: c_int = 3;
    unsafe {
        with(c, |c| {
            let Some(value) = value.as_mut() else {
                return FMI2_ERROR;
            };
            if kind == FMI2_LAST_SUCCESSFUL_TIME {
                *value = c.instance.time();
                FMI2_OK
            } else {
                FMI2_DISCARD
            }
        })
    }
}

/// The functions this FMU does not support: each returns fmi2Error with a message.
macro_rules! unsupported {
    ($($name:ident ( $($arg:ident : $t:ty),* );)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(c: Fmi2Component, $($arg: $t),*) -> Fmi2Status {
                $(let _ = $arg;)*
                unsafe {
                    with(c, |c| {
                        c.log(FMI2_ERROR, "logStatusError", concat!(stringify!($name), " is not supported by this Co-Simulation FMU"));
                        FMI2_ERROR
                    })
                }
            }
        )*
    };
}

unsupported! {
    fmi2GetDirectionalDerivative(a: *const Fmi2ValueReference, b: usize, d: *const Fmi2ValueReference, e: usize, f: *const Fmi2Real, g: *mut Fmi2Real);
    fmi2EnterEventMode();
    fmi2NewDiscreteStates(info: *mut c_void);
    fmi2EnterContinuousTimeMode();
    fmi2CompletedIntegratorStep(a: Fmi2Boolean, b: *mut Fmi2Boolean, d: *mut Fmi2Boolean);
    fmi2SetTime(t: Fmi2Real);
    fmi2SetContinuousStates(x: *const Fmi2Real, n: usize);
    fmi2GetDerivatives(x: *mut Fmi2Real, n: usize);
    fmi2GetEventIndicators(x: *mut Fmi2Real, n: usize);
    fmi2GetContinuousStates(x: *mut Fmi2Real, n: usize);
    fmi2GetNominalsOfContinuousStates(x: *mut Fmi2Real, n: usize);
    fmi2SetRealInputDerivatives(vr: *const Fmi2ValueReference, n: usize, order: *const Fmi2Integer, v: *const Fmi2Real);
    fmi2GetRealOutputDerivatives(vr: *const Fmi2ValueReference, n: usize, order: *const Fmi2Integer, v: *mut Fmi2Real);
    fmi2CancelStep();
    fmi2GetStatus(kind: c_int, value: *mut Fmi2Status);
    fmi2GetIntegerStatus(kind: c_int, value: *mut Fmi2Integer);
    fmi2GetStringStatus(kind: c_int, value: *mut Fmi2String);
}

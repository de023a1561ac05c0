//! 100 000 FMI 2.0 calls and 100 000 FMI 3.0 calls in a random order with random
//! arguments — wrong states, unknown references, NaN and infinite values, null
//! pointers, stale, foreign and garbage FMU states — on a few instances at once:
//! every call returns a status, none panics or crashes, and what the standards
//! promise holds (finite outputs, Booleans that are 0 or 1, the step's report, a
//! serialized state that reads back, a message for every error on an instance that
//! has a logger).
//!
//! One driver runs both versions: [`Api`] is the thin table of each version's C
//! functions it calls.

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_void, CStr, CString};
use std::fmt::Debug;
use std::marker::PhantomData;
use std::ptr::{null, null_mut};

use walker3d::variables::{table, token, Causality, Kind, Start};
use walker3d_fmu::fmi2::*;
use walker3d_fmu::fmi3::*;
use walker3d_fmu::host::{DISCARD, ERROR, FATAL, OK};

type Handle = *mut c_void;
type Status = i32;

const CALLS: usize = 100_000;

/// xorshift64*: a reproducible stream of choices.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
    fn one_in(&mut self, n: u64) -> bool {
        self.next().is_multiple_of(n)
    }
}

/// Values for the variables that are not parameters: inputs that walk and values
/// that must be refused.
const REALS: [f64; 12] = [
    0.0,
    1e-3,
    0.01,
    0.5,
    1.8,
    80.0,
    20_000.0,
    -1.0,
    1e300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];
const INTEGERS: [i32; 5] = [0, 1, -1, i32::MIN, i32::MAX];
/// C `bool` bytes, valid and not.
const BOOLEANS: [u8; 4] = [0, 1, 2, 255];
const STEPS: [f64; 8] = [
    1e-3,
    1e-3,
    1e-2,
    0.0,
    -1e-3,
    f64::NAN,
    f64::INFINITY,
    f64::MIN_POSITIVE,
];
/// A long step, taken now and then (a second of walking).
const LONG_STEP: f64 = 1.0;
const START_TIMES: [f64; 7] = [0.0, 0.0, 0.5, 100.0, -1.0, f64::NAN, f64::INFINITY];
/// The FMUs' log categories (the first four), then names they do not declare.
const CATEGORIES: [&CStr; 6] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusError",
    c"logAll",
    c"logNothing",
    c"",
];
const TIME: u32 = 0;

/// What the host's logger saw on one instance (its instance environment).
#[derive(Default)]
struct Log {
    messages: Cell<usize>,
    last_status: Cell<Status>,
    /// Messages that were not valid: a bad status, category or string.
    faults: RefCell<Vec<String>>,
}

/// The FMI 3.0 logger: counts the messages and checks each is valid UTF-8 under a
/// declared category (it must not panic: it is called from C).
unsafe extern "C" fn count_message(
    environment: Handle,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    let log = unsafe { &*(environment as *const Log) };
    log.messages.set(log.messages.get() + 1);
    log.last_status.set(status);
    let text = |s: *const c_char| (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_str().ok());
    let category = text(category).flatten();
    let declared = category.is_some_and(|c| CATEGORIES[..4].iter().any(|k| k.to_bytes() == c.as_bytes()));
    let message = text(message).flatten();
    if !(declared && message.is_some() && (OK..=FATAL).contains(&status)) {
        log.faults.borrow_mut().push(format!(
            "status {status}, category {category:?}, message {message:?}"
        ));
    }
}

/// What fmi3DoStep reports besides its status (FMI 2.0: fmi2GetBooleanStatus and
/// fmi2GetRealStatus after the step).
struct StepReport {
    event_handling_needed: u8,
    terminate: u8,
    early_return: u8,
    last_successful_time: f64,
}

/// A step's status and, unless it was passed null output pointers, its report.
type Step = (Status, Option<StepReport>);
type Lifecycle = unsafe extern "C" fn(Handle) -> Status;
type StateSlot = unsafe extern "C" fn(Handle, *mut Handle) -> Status;
type Getter<T> = unsafe fn(Handle, *const u32, usize, *mut T, usize) -> Status;
type Setter<T> = unsafe fn(Handle, *const u32, usize, *const T, usize) -> Status;

/// One FMI version's C API as the driver calls it. `nValues` is FMI 3.0's; FMI 2.0
/// drops it (the driver's arrays always hold `max(n, nValues)` values).
trait Api {
    const NAME: &'static str;
    /// Whether instances can have a logger: FMI 2.0's is variadic, which stable Rust
    /// cannot define, so the FMI 2.0 instances are silent.
    const LOGS: bool;
    const EARLY_RETURN: bool;
    /// Whether the array calls take `nValues`.
    const N_VALUES: bool;
    /// The number of wrong instantiations (`flaw` 1 ..= FLAWS), each refused.
    const FLAWS: usize;
    type Boolean: Copy + Default + Debug + From<u8> + Into<i64>;
    type Integer: Copy + Default + Debug + From<i32> + Into<i64>;
    const EXIT_INITIALIZATION: Lifecycle;
    const TERMINATE: Lifecycle;
    const RESET: Lifecycle;
    const FREE_INSTANCE: unsafe extern "C" fn(Handle);
    const GET_STATE: StateSlot;
    const FREE_STATE: StateSlot;
    const SET_STATE: unsafe extern "C" fn(Handle, Handle) -> Status;
    const STATE_SIZE: unsafe extern "C" fn(Handle, Handle, *mut usize) -> Status;
    const GET_REAL: Getter<f64>;
    const SET_REAL: Setter<f64>;
    const GET_INTEGER: Getter<Self::Integer>;
    const SET_INTEGER: Setter<Self::Integer>;
    const GET_BOOLEAN: Getter<Self::Boolean>;
    const SET_BOOLEAN: Setter<Self::Boolean>;

    unsafe fn instantiate(flaw: usize, logging_on: bool, early_return: bool, log: Option<&Log>) -> Handle;
    unsafe fn set_debug_logging(c: Handle, on: bool, n: usize, categories: *const *const c_char) -> Status;
    unsafe fn enter_initialization(c: Handle, start: f64) -> Status;
    unsafe fn serialize(c: Handle, state: Handle, bytes: *mut u8, size: usize) -> Status;
    unsafe fn deserialize(c: Handle, bytes: *const u8, size: usize, state: *mut Handle) -> Status;
    /// The step; the report unless `null_outputs` (then null output pointers).
    unsafe fn do_step(c: Handle, current: f64, step: f64, null_outputs: bool) -> Step;
    /// A get or set of a type the FMU has no variable of, chosen by `which`.
    unsafe fn absent_type(c: Handle, which: u64, vr: *const u32, n: usize) -> Status;
    /// A call the FMU does not support, chosen by `which`.
    unsafe fn unsupported(c: Handle, which: u64) -> Status;
    /// A call only this version has, with its arguments drawn from `rng`.
    unsafe fn own_call(c: Handle, rng: &mut Random, vr: u32) -> Status;
}

struct Fmi2;

impl Api for Fmi2 {
    const NAME: &'static str = "FMI 2.0";
    const LOGS: bool = false;
    const EARLY_RETURN: bool = false;
    const N_VALUES: bool = false;
    const FLAWS: usize = 4;
    type Boolean = Fmi2Boolean;
    type Integer = Fmi2Integer;
    const EXIT_INITIALIZATION: Lifecycle = fmi2ExitInitializationMode;
    const TERMINATE: Lifecycle = fmi2Terminate;
    const RESET: Lifecycle = fmi2Reset;
    const FREE_INSTANCE: unsafe extern "C" fn(Handle) = fmi2FreeInstance;
    const GET_STATE: StateSlot = fmi2GetFMUstate;
    const FREE_STATE: StateSlot = fmi2FreeFMUstate;
    const SET_STATE: unsafe extern "C" fn(Handle, Handle) -> Status = fmi2SetFMUstate;
    const STATE_SIZE: unsafe extern "C" fn(Handle, Handle, *mut usize) -> Status = fmi2SerializedFMUstateSize;
    const GET_REAL: Getter<f64> = |c, vr, n, v, _| unsafe { fmi2GetReal(c, vr, n, v) };
    const SET_REAL: Setter<f64> = |c, vr, n, v, _| unsafe { fmi2SetReal(c, vr, n, v) };
    const GET_INTEGER: Getter<i32> = |c, vr, n, v, _| unsafe { fmi2GetInteger(c, vr, n, v) };
    const SET_INTEGER: Setter<i32> = |c, vr, n, v, _| unsafe { fmi2SetInteger(c, vr, n, v) };
    const GET_BOOLEAN: Getter<i32> = |c, vr, n, v, _| unsafe { fmi2GetBoolean(c, vr, n, v) };
    const SET_BOOLEAN: Setter<i32> = |c, vr, n, v, _| unsafe { fmi2SetBoolean(c, vr, n, v) };

    unsafe fn instantiate(flaw: usize, logging_on: bool, _early_return: bool, _log: Option<&Log>) -> Handle {
        let callbacks = Fmi2CallbackFunctions::silent();
        let guid = CString::new(token(table())).unwrap();
        let (fmu_type, guid, functions) = match flaw {
            0 => (1, guid.as_ptr(), &raw const callbacks),
            1 => (1, c"{not-this-one}".as_ptr(), &raw const callbacks),
            2 => (1, null(), &raw const callbacks),
            3 => (0, guid.as_ptr(), &raw const callbacks),
            _ => (1, guid.as_ptr(), null()),
        };
        let name = if logging_on { c"random".as_ptr() } else { null() };
        unsafe { fmi2Instantiate(name, fmu_type, guid, null(), functions, 0, i32::from(logging_on)) }
    }
    unsafe fn set_debug_logging(c: Handle, on: bool, n: usize, categories: *const *const c_char) -> Status {
        unsafe { fmi2SetDebugLogging(c, i32::from(on), n, categories) }
    }
    unsafe fn enter_initialization(c: Handle, _start: f64) -> Status {
        unsafe { fmi2EnterInitializationMode(c) }
    }
    unsafe fn serialize(c: Handle, state: Handle, bytes: *mut u8, size: usize) -> Status {
        unsafe { fmi2SerializeFMUstate(c, state, bytes.cast(), size) }
    }
    unsafe fn deserialize(c: Handle, bytes: *const u8, size: usize, state: *mut Handle) -> Status {
        unsafe { fmi2DeSerializeFMUstate(c, bytes.cast(), size, state) }
    }
    unsafe fn do_step(c: Handle, current: f64, step: f64, null_outputs: bool) -> Step {
        const TERMINATED: i32 = 3;
        const LAST_SUCCESSFUL_TIME: i32 = 2;
        let status = unsafe { fmi2DoStep(c, current, step, 1) };
        if null_outputs {
            let refused = unsafe {
                [
                    fmi2GetBooleanStatus(c, TERMINATED, null_mut()),
                    fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, null_mut()),
                ]
            };
            assert_eq!(refused, [ERROR; 2], "fmi2Get*Status with a null value");
            return (status, None);
        }
        let (mut terminated, mut last) = (0, f64::NAN);
        let report = unsafe {
            [
                fmi2GetBooleanStatus(c, TERMINATED, &mut terminated),
                fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, &mut last),
            ]
        };
        let report = (report == [OK; 2]).then(|| StepReport {
            event_handling_needed: 0,
            terminate: u8::try_from(terminated).unwrap_or(u8::MAX),
            early_return: 0,
            last_successful_time: last,
        });
        (status, report)
    }
    unsafe fn absent_type(c: Handle, which: u64, vr: *const u32, n: usize) -> Status {
        let mut strings: Vec<*const c_char> = vec![null(); n];
        unsafe {
            match which % 2 {
                0 => fmi2GetString(c, vr, n, strings.as_mut_ptr()),
                _ => fmi2SetString(c, vr, n, strings.as_ptr()),
            }
        }
    }
    unsafe fn unsupported(c: Handle, which: u64) -> Status {
        let mut x = [0.0; 2];
        let mut status = 0;
        unsafe {
            match which % 6 {
                0 => fmi2EnterEventMode(c),
                1 => fmi2SetTime(c, 0.5),
                2 => fmi2GetContinuousStates(c, x.as_mut_ptr(), 2),
                3 => fmi2GetDirectionalDerivative(c, &TIME, 1, &TIME, 1, x.as_ptr(), x.as_mut_ptr()),
                4 => fmi2CancelStep(c),
                _ => fmi2GetStatus(c, 0, &mut status),
            }
        }
    }
    unsafe fn own_call(c: Handle, rng: &mut Random, _vr: u32) -> Status {
        let kind = rng.below(5) as i32;
        let (mut flag, mut real) = (0, 0.0);
        unsafe {
            match rng.below(3) {
                0 => fmi2SetupExperiment(c, 0, 0.0, rng.pick(&START_TIMES), 0, 0.0),
                1 => fmi2GetBooleanStatus(c, kind, &mut flag),
                _ => fmi2GetRealStatus(c, kind, &mut real),
            }
        }
    }
}

struct Fmi3;

impl Api for Fmi3 {
    const NAME: &'static str = "FMI 3.0";
    const LOGS: bool = true;
    const EARLY_RETURN: bool = true;
    const N_VALUES: bool = true;
    const FLAWS: usize = 6;
    type Boolean = Fmi3Boolean;
    type Integer = Fmi3Int64;
    const EXIT_INITIALIZATION: Lifecycle = fmi3ExitInitializationMode;
    const TERMINATE: Lifecycle = fmi3Terminate;
    const RESET: Lifecycle = fmi3Reset;
    const FREE_INSTANCE: unsafe extern "C" fn(Handle) = fmi3FreeInstance;
    const GET_STATE: StateSlot = fmi3GetFMUState;
    const FREE_STATE: StateSlot = fmi3FreeFMUState;
    const SET_STATE: unsafe extern "C" fn(Handle, Handle) -> Status = fmi3SetFMUState;
    const STATE_SIZE: unsafe extern "C" fn(Handle, Handle, *mut usize) -> Status = fmi3SerializedFMUStateSize;
    const GET_REAL: Getter<f64> = |c, vr, n, v, nv| unsafe { fmi3GetFloat64(c, vr, n, v, nv) };
    const SET_REAL: Setter<f64> = |c, vr, n, v, nv| unsafe { fmi3SetFloat64(c, vr, n, v, nv) };
    const GET_INTEGER: Getter<i64> = |c, vr, n, v, nv| unsafe { fmi3GetInt64(c, vr, n, v, nv) };
    const SET_INTEGER: Setter<i64> = |c, vr, n, v, nv| unsafe { fmi3SetInt64(c, vr, n, v, nv) };
    const GET_BOOLEAN: Getter<u8> = |c, vr, n, v, nv| unsafe { fmi3GetBoolean(c, vr, n, v, nv) };
    const SET_BOOLEAN: Setter<u8> = |c, vr, n, v, nv| unsafe { fmi3SetBoolean(c, vr, n, v, nv) };

    unsafe fn instantiate(flaw: usize, logging_on: bool, early_return: bool, log: Option<&Log>) -> Handle {
        let right = CString::new(token(table())).unwrap();
        let (logger, environment) = match log {
            Some(log) => (
                Some(count_message as Fmi3LogMessageCallback),
                log as *const Log as Handle,
            ),
            None => (None, null_mut()),
        };
        let token = match flaw {
            1 => c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
            2 => null(),
            _ => right.as_ptr(),
        };
        let (on, early) = (u8::from(logging_on), u8::from(early_return));
        let name = c"random".as_ptr();
        let required = [TIME];
        let (event_mode, required, n_required) = match flaw {
            3 => (1, null(), 0),
            4 => (0, required.as_ptr(), 1),
            _ => (0, null(), 0),
        };
        unsafe {
            match flaw {
                5 => fmi3InstantiateModelExchange(name, token, null(), 0, on, environment, logger),
                6 => fmi3InstantiateScheduledExecution(
                    name,
                    token,
                    null(),
                    0,
                    on,
                    environment,
                    logger,
                    null(),
                    null(),
                    null(),
                ),
                _ => fmi3InstantiateCoSimulation(
                    name,
                    token,
                    null(),
                    0,
                    on,
                    event_mode,
                    early,
                    required,
                    n_required,
                    environment,
                    logger,
                    null(),
                ),
            }
        }
    }
    unsafe fn set_debug_logging(c: Handle, on: bool, n: usize, categories: *const *const c_char) -> Status {
        unsafe { fmi3SetDebugLogging(c, u8::from(on), n, categories) }
    }
    unsafe fn enter_initialization(c: Handle, start: f64) -> Status {
        unsafe { fmi3EnterInitializationMode(c, 0, 0.0, start, 0, 0.0) }
    }
    unsafe fn serialize(c: Handle, state: Handle, bytes: *mut u8, size: usize) -> Status {
        unsafe { fmi3SerializeFMUState(c, state, bytes, size) }
    }
    unsafe fn deserialize(c: Handle, bytes: *const u8, size: usize, state: *mut Handle) -> Status {
        unsafe { fmi3DeserializeFMUState(c, bytes, size, state) }
    }
    unsafe fn do_step(c: Handle, current: f64, step: f64, null_outputs: bool) -> Step {
        // Filled with what a correct FMU never reports, to see each one written.
        let mut r = StepReport {
            event_handling_needed: 7,
            terminate: 7,
            early_return: 7,
            last_successful_time: f64::NAN,
        };
        let terminate = if null_outputs {
            null_mut()
        } else {
            &raw mut r.terminate
        };
        let last = if null_outputs {
            null_mut()
        } else {
            &raw mut r.last_successful_time
        };
        let status = unsafe {
            fmi3DoStep(
                c,
                current,
                step,
                1,
                &mut r.event_handling_needed,
                terminate,
                &mut r.early_return,
                last,
            )
        };
        if null_outputs {
            assert_eq!(status, ERROR, "fmi3DoStep with null outputs");
            return (status, None);
        }
        (status, Some(r))
    }
    unsafe fn absent_type(c: Handle, which: u64, vr: *const u32, n: usize) -> Status {
        let (mut ints, mut bytes, mut floats) = (vec![0i32; n], vec![0u8; n], vec![0f32; n]);
        let (mut strings, mut sizes) = (vec![null::<c_char>(); n], vec![0usize; n]);
        let mut binaries = vec![null::<u8>(); n];
        unsafe {
            match which % 6 {
                0 => fmi3GetInt32(c, vr, n, ints.as_mut_ptr(), n),
                1 => fmi3SetUInt8(c, vr, n, bytes.as_ptr(), n),
                2 => fmi3GetString(c, vr, n, strings.as_mut_ptr(), n),
                3 => fmi3GetBinary(c, vr, n, sizes.as_mut_ptr(), binaries.as_mut_ptr(), n),
                4 => fmi3GetClock(c, vr, n, bytes.as_mut_ptr()),
                _ => fmi3SetFloat32(c, vr, n, floats.as_mut_ptr(), n),
            }
        }
    }
    unsafe fn unsupported(c: Handle, which: u64) -> Status {
        let mut flags = [0u8; 5];
        let mut x = [0.0; 2];
        let [a, b, d, e, f] = flags.each_mut().map(|x| x as *mut u8);
        unsafe {
            match which % 6 {
                0 => fmi3EnterEventMode(c),
                1 => fmi3EnterStepMode(c),
                2 => fmi3UpdateDiscreteStates(c, a, b, d, e, f, x.as_mut_ptr()),
                3 => fmi3GetDirectionalDerivative(c, &TIME, 1, &TIME, 1, x.as_ptr(), 1, x.as_mut_ptr(), 1),
                4 => fmi3SetTime(c, 0.5),
                _ => fmi3GetContinuousStates(c, x.as_mut_ptr(), 2),
            }
        }
    }
    unsafe fn own_call(c: Handle, rng: &mut Random, vr: u32) -> Status {
        if rng.one_in(2) {
            let mut n = usize::MAX;
            let out = if rng.one_in(8) { null_mut() } else { &raw mut n };
            let status = unsafe { fmi3GetNumberOfVariableDependencies(c, vr, out) };
            assert!(
                status != OK || n == 0,
                "{vr}: {n} dependencies, the XML declares none"
            );
            return status;
        }
        let count = rng.pick(&[0, 0, 1, 3]);
        let mut indices = [0usize; 3];
        let mut independents = [0u32; 3];
        let mut kinds = [0i32; 3];
        let status = unsafe {
            fmi3GetVariableDependencies(
                c,
                vr,
                indices.as_mut_ptr(),
                independents.as_mut_ptr(),
                indices.as_mut_ptr(),
                kinds.as_mut_ptr(),
                count,
            )
        };
        assert!(status != OK || count == 0, "{vr}: {count} dependencies accepted");
        status
    }
}

/// One instance and what the host knows of it.
struct Slot {
    c: Handle,
    log: Option<Box<Log>>,
    early_return: bool,
    /// Whether the walker fell in a step and nothing since could have revived it.
    fell: bool,
    /// The log categories as the host set them: events, warnings, errors, all.
    categories: [bool; 4],
    /// The names of the last calls on it, for the message of a failed property.
    trace: Vec<&'static str>,
}

impl Slot {
    fn errors_reach_host(&self) -> bool {
        self.log.is_some() && (self.categories[2] || self.categories[3])
    }
}

/// The references, counts and null pointers of one array call.
struct Array {
    vr: Vec<u32>,
    n: usize,
    n_values: usize,
    null_vr: bool,
    null_values: bool,
}

impl Array {
    fn vr(&self) -> *const u32 {
        if self.null_vr {
            null()
        } else {
            self.vr.as_ptr()
        }
    }
    /// The length of the values array (what FMI 2.0, which has no `nValues`, reads).
    fn len(&self) -> usize {
        self.n.max(self.n_values)
    }
}

/// What a run saw.
#[derive(Debug, Default)]
struct Tally {
    calls: usize,
    statuses: [usize; 5],
    /// The statuses by call.
    by_call: std::collections::BTreeMap<&'static str, [usize; 5]>,
    steps: usize,
    falls: usize,
    refused_instantiations: usize,
    states_taken: usize,
    states_read: usize,
    messages: usize,
    /// Error and discard statuses whose message to the logger was checked.
    refusals_heard: usize,
    /// Panics the FMU caught at its boundary (each an fmi*Error).
    caught_panics: Vec<String>,
    /// Properties that failed, with the instance's last calls.
    violations: Vec<String>,
}

thread_local! {
    static PANICS: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

/// Panics are recorded by thread (the FMU catches its own, the driver asks).
fn record_panics() {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICS.with(|p| p.borrow_mut().push(info.to_string()));
            default(info);
        }));
    });
}

const MAX_STATES: usize = 48;

/// Random calls on a few instances of one FMI version.
struct Driver<V> {
    rng: Random,
    references: Vec<u32>,
    real_outputs: Vec<u32>,
    /// The real parameters: reference, start, min and max.
    parameters: Vec<(u32, f64, f64, f64)>,
    slots: Vec<Slot>,
    /// FMU states and the slot of the instance that made each.
    states: Vec<(usize, Handle)>,
    serialized: Vec<Vec<u8>>,
    tally: Tally,
    version: PhantomData<V>,
}

impl<V: Api> Driver<V> {
    fn new(seed: u64, instances: usize) -> Self {
        let table = table();
        let mut references: Vec<u32> = table.iter().map(|v| v.value_reference).collect();
        references.extend([9999, u32::MAX]);
        let real_outputs = table
            .iter()
            .filter(|v| v.causality() == Causality::Output && v.kind() == Kind::Real)
            .map(|v| v.value_reference)
            .collect();
        let parameters = table
            .iter()
            .filter_map(|v| match (v.causality(), v.start(), v.min(), v.max()) {
                (Causality::Parameter, Some(Start::Real(start)), Some(min), Some(max)) => {
                    Some((v.value_reference, start, min, max))
                }
                _ => None,
            })
            .collect();
        let mut driver = Self {
            rng: Random(seed),
            references,
            real_outputs,
            parameters,
            slots: Vec::new(),
            states: Vec::new(),
            serialized: Vec::new(),
            tally: Tally::default(),
            version: PhantomData,
        };
        driver.slots = (0..instances).map(|_| driver.instantiate()).collect();
        driver
    }

    fn run(mut self, calls: usize) -> Tally {
        record_panics();
        while self.tally.calls < calls {
            let i = self.rng.below(self.slots.len());
            let on_null = self.rng.one_in(64);
            let c = if on_null { null_mut() } else { self.slots[i].c };
            let slot = &self.slots[i];
            let logged_before = slot.log.as_ref().map_or(0, |l| l.messages.get());
            let must_log = !on_null && slot.errors_reach_host();
            let panics_before = PANICS.with(|p| p.borrow().len());
            let Some((name, status)) = self.call(i, c) else {
                continue;
            };
            let trace = &mut self.slots[i].trace;
            if trace.len() == 24 {
                trace.remove(0);
            }
            trace.push(name);
            self.tally.calls += 1;
            let Some(count) = self.tally.statuses.get_mut(status as usize) else {
                self.violation(i, format!("{name} returned status {status}"));
                continue;
            };
            *count += 1;
            if status == OK && matches!(name, "reset" | "set FMU state") {
                self.slots[i].fell = false;
            }
            self.tally.by_call.entry(name).or_default()[status as usize] += 1;
            if on_null && status != ERROR {
                self.violation(i, format!("{name} on a null instance returned {status}"));
            }
            if must_log && (status == ERROR || status == DISCARD) {
                let log = self.slots[i].log.as_ref().expect("an instance with a logger");
                let (messages, last) = (log.messages.get(), log.last_status.get());
                self.tally.refusals_heard += 1;
                if messages == logged_before || last != status {
                    let why = format!(
                        "{name} returned {status}: {} messages, the last with status {last}",
                        messages - logged_before
                    );
                    self.violation(i, why);
                }
            }
            let panics: Vec<String> = PANICS.with(|p| p.borrow()[panics_before..].to_vec());
            for p in panics {
                let trace = &self.slots[i].trace;
                self.tally
                    .caught_panics
                    .push(format!("{name}: {p} (last calls {trace:?})"));
            }
        }
        for i in 0..self.slots.len() {
            self.free_states_of(i);
        }
        for slot in std::mem::take(&mut self.slots) {
            self.retire(slot);
        }
        self.tally
    }

    fn violation(&mut self, i: usize, what: String) {
        if self.tally.violations.len() < 20 {
            let trace = &self.slots[i].trace;
            self.tally
                .violations
                .push(format!("{}: {what} (last calls {trace:?})", V::NAME));
        }
    }

    /// One random call on slot `i` through `c` (its instance or null): its name and
    /// status, or `None` for the instance's replacement.
    fn call(&mut self, i: usize, c: Handle) -> Option<(&'static str, Status)> {
        let which = self.rng.next();
        let vr = self.rng.pick(&self.references);
        let status = unsafe {
            match self.rng.below(48) {
                0..=3 => ("set Real", self.set(i, c, V::SET_REAL, Self::real_for)),
                4..=6 => (
                    "get Real",
                    self.get(i, c, V::GET_REAL, |d, vr, x| {
                        !d.real_outputs.contains(&vr) || x.is_finite()
                    }),
                ),
                7 => (
                    "get Integer",
                    self.get(i, c, V::GET_INTEGER, |_, _, n| n.into() >= 0),
                ),
                8 => (
                    "set Integer",
                    self.set(i, c, V::SET_INTEGER, |d, _| d.rng.pick(&INTEGERS).into()),
                ),
                9 => (
                    "get Boolean",
                    self.get(i, c, V::GET_BOOLEAN, |_, _, b| matches!(b.into(), 0 | 1)),
                ),
                10 => (
                    "set Boolean",
                    self.set(i, c, V::SET_BOOLEAN, |d, _| d.rng.pick(&BOOLEANS).into()),
                ),
                11 => ("get or set an absent type", self.absent_type(i, c, which)),
                12 | 13 => (
                    "enter initialization",
                    V::enter_initialization(c, self.rng.pick(&START_TIMES)),
                ),
                14..=16 => ("exit initialization", (V::EXIT_INITIALIZATION)(c)),
                17..=30 => ("do step", self.do_step(i, c)),
                31 => ("terminate", (V::TERMINATE)(c)),
                32 => ("reset", (V::RESET)(c)),
                33 | 34 => ("get FMU state", self.get_state(i, c)),
                35 => ("set FMU state", self.set_state(i, c)),
                36 | 37 => ("free FMU state", self.free_state(i, c)),
                38 => ("serialized size", self.state_size(i, c)),
                39 | 40 => ("serialize", self.serialize(i, c)),
                41 | 42 => ("deserialize", self.deserialize(i, c)),
                43 => ("set debug logging", self.set_debug_logging(i, c)),
                44 => ("unsupported", self.unsupported(i, c, which)),
                45 | 46 => ("own call", V::own_call(c, &mut self.rng, vr)),
                _ => {
                    self.replace(i);
                    return None;
                }
            }
        };
        Some(status)
    }

    /// A value for `vr`: for a parameter mostly its start value (whose gait is solved
    /// once) or one outside its range, now and then another inside it (a gait solve,
    /// which may fail); for the others one of [`REALS`].
    fn real_for(&mut self, vr: u32) -> f64 {
        let Some(&(_, start, min, max)) = self.parameters.iter().find(|p| p.0 == vr) else {
            return self.rng.pick(&REALS);
        };
        match self.rng.below(64) {
            0 => min + (max - min) * (self.rng.next() >> 11) as f64 / (1u64 << 53) as f64,
            1..=24 => start,
            25..=34 => min - 1.0 - min.abs(),
            35..=44 => max + 1.0 + max.abs(),
            _ => self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        }
    }

    fn array(&mut self) -> Array {
        let n: usize = self.rng.pick(&[1, 1, 1, 2, 5, 0]);
        let vr = (0..n).map(|_| self.rng.pick(&self.references)).collect();
        let n_values = match self.rng.below(16) {
            0 if V::N_VALUES => n + 1,
            1 if V::N_VALUES => n.saturating_sub(1),
            _ => n,
        };
        Array {
            vr,
            n,
            n_values,
            null_vr: self.rng.one_in(32),
            null_values: self.rng.one_in(32),
        }
    }

    /// A wrong array (null with values to pass, or as many values as references)
    /// must be an error.
    fn check_array(&mut self, i: usize, a: &Array, status: Status) {
        let null = a.n > 0 && (a.null_vr || a.null_values);
        if (null || a.n != a.n_values) && status != ERROR {
            let why = format!(
                "{} references, {} values, null: {null}: status {status}",
                a.n, a.n_values
            );
            self.violation(i, why);
        }
    }

    unsafe fn get<T: Copy + Default + Debug>(
        &mut self,
        i: usize,
        c: Handle,
        get: Getter<T>,
        valid: fn(&Self, u32, T) -> bool,
    ) -> Status {
        let a = self.array();
        let mut values = vec![T::default(); a.len()];
        let out = if a.null_values {
            null_mut()
        } else {
            values.as_mut_ptr()
        };
        let status = unsafe { get(c, a.vr(), a.n, out, a.n_values) };
        self.check_array(i, &a, status);
        if status == OK {
            let bad: Vec<String> =
                a.vr.iter()
                    .zip(values)
                    .filter(|&(vr, x)| !valid(self, *vr, x))
                    .map(|(vr, x)| format!("a get of {vr} gave {x:?}"))
                    .collect();
            bad.into_iter().for_each(|why| self.violation(i, why));
        }
        status
    }

    unsafe fn set<T: Copy>(
        &mut self,
        i: usize,
        c: Handle,
        set: Setter<T>,
        value: fn(&mut Self, u32) -> T,
    ) -> Status {
        let a = self.array();
        let values: Vec<T> = (0..a.len())
            .map(|k| value(self, a.vr.get(k).copied().unwrap_or(TIME)))
            .collect();
        let input = if a.null_values { null() } else { values.as_ptr() };
        let status = unsafe { set(c, a.vr(), a.n, input, a.n_values) };
        self.check_array(i, &a, status);
        status
    }

    unsafe fn absent_type(&mut self, i: usize, c: Handle, which: u64) -> Status {
        let a = self.array();
        let status = unsafe { V::absent_type(c, which, a.vr(), a.n) };
        if a.n > 0 && status != ERROR {
            self.violation(
                i,
                format!("a type without variables, {} references: {status}", a.n),
            );
        }
        status
    }

    unsafe fn unsupported(&mut self, i: usize, c: Handle, which: u64) -> Status {
        let status = unsafe { V::unsupported(c, which) };
        if status != ERROR {
            self.violation(i, format!("unsupported call {} returned {status}", which % 6));
        }
        status
    }

    /// A step from where the instance is (mostly), or from elsewhere, of a random
    /// length; what the step reports is checked against its status.
    unsafe fn do_step(&mut self, i: usize, c: Handle) -> Status {
        let mut now = f64::NAN;
        let now = match unsafe { (V::GET_REAL)(c, &TIME, 1, &mut now, 1) } {
            OK => now,
            _ => 0.0,
        };
        let current = match self.rng.below(12) {
            0 => 0.0,
            1 => now + 0.5,
            2 => f64::NAN,
            3 => now - 1e-3,
            _ => now,
        };
        let step = if self.rng.one_in(200) {
            LONG_STEP
        } else {
            self.rng.pick(&STEPS)
        };
        let (status, report) = unsafe { V::do_step(c, current, step, self.rng.one_in(16)) };
        let Some(r) = report else { return status };
        // current + step: exactly when the step starts where the instance is, else to
        // within the FMU's tolerance on where a step starts.
        let end = current + step;
        let tolerance = if current == now {
            0.0
        } else {
            1e-9 * end.abs().max(1.0)
        };
        let walked =
            r.terminate == 0 && r.early_return == 0 && (r.last_successful_time - end).abs() <= tolerance;
        // With early return allowed: back at the first touchdown or liftoff inside
        // the step, strictly after its start.
        let contact_return = self.slots[i].early_return
            && r.terminate == 0
            && r.early_return == 1
            && r.last_successful_time > current
            && r.last_successful_time < end;
        // A fall with early return: the step is not taken.
        let ended_early = self.slots[i].early_return
            && r.terminate == 1
            && r.early_return == 1
            && r.last_successful_time == now;
        let fell = r.terminate == 1 && r.early_return == 0;
        let consistent = match status {
            _ if self.slots[i].fell => status == ERROR,
            OK => r.event_handling_needed == 0 && (walked || contact_return || ended_early),
            DISCARD => r.event_handling_needed == 0 && fell,
            _ => true,
        };
        if !consistent {
            let why = format!(
                "a step from {current:?} by {step:?} at {now:?} returned {status} with eventHandlingNeeded {}, terminateSimulation {}, earlyReturn {}, lastSuccessfulTime {:?}",
                r.event_handling_needed, r.terminate, r.early_return, r.last_successful_time
            );
            self.violation(i, why);
        }
        match status {
            _ if self.slots[i].fell => {}
            OK if walked || contact_return => self.tally.steps += 1,
            OK | DISCARD => {
                self.tally.falls += 1;
                self.slots[i].fell = true;
            }
            _ => {}
        }
        status
    }

    /// A state of slot `i`'s instance, if it has one.
    fn own_state(&mut self, i: usize) -> Option<usize> {
        let own: Vec<usize> = (0..self.states.len())
            .filter(|&k| self.states[k].0 == i)
            .collect();
        (!own.is_empty()).then(|| own[self.rng.below(own.len())])
    }

    /// Any state, or now and then null.
    fn any_state(&mut self) -> Handle {
        if self.states.is_empty() || self.rng.one_in(16) {
            null_mut()
        } else {
            self.states[self.rng.below(self.states.len())].1
        }
    }

    /// Keeps a new state of slot `i` (or frees it when there are many).
    unsafe fn keep_state(&mut self, i: usize, mut s: Handle) {
        if self.states.len() < MAX_STATES {
            self.states.push((i, s));
        } else {
            let status = unsafe { (V::FREE_STATE)(self.slots[i].c, &mut s) };
            assert!(status == OK && s.is_null(), "freeing a new state: {status}");
        }
    }

    /// Writes a state into `s` through `write` (a new one if null, else in place,
    /// or no place at all now and then) and keeps a new one.
    unsafe fn write_state(&mut self, i: usize, write: impl FnOnce(*mut Handle) -> Status) -> Status {
        if self.rng.one_in(12) {
            return write(null_mut());
        }
        let target = if self.rng.one_in(3) {
            self.own_state(i)
        } else {
            None
        };
        let mut s = target.map_or(null_mut(), |k| self.states[k].1);
        let status = write(&mut s);
        match target {
            Some(k) if s != self.states[k].1 => self.violation(i, format!("a state was moved: {status}")),
            Some(_) => {}
            None if status == OK && !s.is_null() => unsafe { self.keep_state(i, s) },
            None if !s.is_null() => self.violation(i, format!("a state was handed out with status {status}")),
            None if status == OK => self.violation(i, "no state was handed out".into()),
            None => {}
        }
        status
    }

    unsafe fn get_state(&mut self, i: usize, c: Handle) -> Status {
        let status = unsafe { self.write_state(i, |s| (V::GET_STATE)(c, s)) };
        self.tally.states_taken += usize::from(status == OK);
        status
    }

    /// Mostly one of the instance's own states (another's costs a gait solve).
    unsafe fn set_state(&mut self, i: usize, c: Handle) -> Status {
        let own = self.own_state(i).filter(|_| !self.rng.one_in(4));
        let s = match own {
            Some(k) => self.states[k].1,
            None => self.any_state(),
        };
        unsafe { (V::SET_STATE)(c, s) }
    }

    unsafe fn free_state(&mut self, i: usize, c: Handle) -> Status {
        let Some(k) = self.own_state(i).filter(|_| !self.rng.one_in(8)) else {
            let mut none = null_mut();
            let slot = if self.rng.one_in(2) {
                null_mut()
            } else {
                &raw mut none
            };
            return unsafe { (V::FREE_STATE)(c, slot) };
        };
        let mut s = self.states[k].1;
        let status = unsafe { (V::FREE_STATE)(c, &mut s) };
        if s.is_null() {
            self.states.swap_remove(k);
        } else if status == OK {
            self.violation(i, "a freed state was not set to null".into());
        }
        status
    }

    fn free_states_of(&mut self, i: usize) {
        let c = self.slots[i].c;
        self.states.retain(|&(owner, mut s)| {
            if owner == i {
                let status = unsafe { (V::FREE_STATE)(c, &mut s) };
                assert!(status == OK && s.is_null(), "freeing a state: {status}");
            }
            owner != i
        });
    }

    unsafe fn state_size(&mut self, i: usize, c: Handle) -> Status {
        let s = self.any_state();
        let mut size = 0;
        let out = if self.rng.one_in(16) {
            null_mut()
        } else {
            &raw mut size
        };
        let status = unsafe { (V::STATE_SIZE)(c, s, out) };
        if status == OK && size == 0 {
            self.violation(i, "a serialized state of 0 bytes".into());
        }
        status
    }

    /// A state's bytes, into a buffer of the size asked (mostly); bytes written are
    /// read back into a state that serializes to the same bytes.
    unsafe fn serialize(&mut self, i: usize, c: Handle) -> Status {
        let s = self.any_state();
        let mut size = 0;
        unsafe { (V::STATE_SIZE)(c, s, &mut size) };
        let size = match self.rng.below(8) {
            0 => size.saturating_sub(1),
            1 => size + 1,
            _ => size,
        };
        let mut bytes = vec![0u8; size];
        let out = if self.rng.one_in(16) {
            null_mut()
        } else {
            bytes.as_mut_ptr()
        };
        let status = unsafe { V::serialize(c, s, out, size) };
        if status == OK {
            let mut copy = null_mut();
            let mut again = vec![0u8; size];
            let read = unsafe {
                [
                    V::deserialize(c, bytes.as_ptr(), size, &mut copy),
                    V::serialize(c, copy, again.as_mut_ptr(), size),
                    (V::FREE_STATE)(c, &mut copy),
                ]
            };
            if read != [OK; 3] || again != bytes {
                self.violation(i, format!("serialized bytes do not read back: {read:?}"));
            }
            if self.serialized.len() < 16 {
                self.serialized.push(bytes);
            } else {
                let k = self.rng.below(16);
                self.serialized[k] = bytes;
            }
        }
        status
    }

    /// Bytes to read a state from: a serialized state, cut short or with a few bytes
    /// changed, or garbage; `None` for a null pointer.
    fn bytes(&mut self) -> Option<Vec<u8>> {
        let garbage = |rng: &mut Random, n: usize| (0..n).map(|_| rng.next() as u8).collect::<Vec<u8>>();
        let kind = self.rng.below(8);
        if kind == 0 {
            return None;
        }
        if kind < 3 || self.serialized.is_empty() {
            let n = self.rng.below(400);
            let mut bytes = if kind == 2 {
                b"walker3d-fmu".to_vec()
            } else {
                Vec::new()
            };
            bytes.extend(garbage(&mut self.rng, n));
            return Some(bytes);
        }
        let mut bytes = self.serialized[self.rng.below(self.serialized.len())].clone();
        match kind {
            3 => bytes.truncate(self.rng.below(bytes.len())),
            4 | 5 => {
                for _ in 0..1 + self.rng.below(3) {
                    let k = self.rng.below(bytes.len());
                    bytes[k] = self.rng.next() as u8;
                }
            }
            _ => {}
        }
        Some(bytes)
    }

    unsafe fn deserialize(&mut self, i: usize, c: Handle) -> Status {
        let bytes = self.bytes();
        let (data, size) = bytes.as_ref().map_or((null(), 100), |b| (b.as_ptr(), b.len()));
        let status = unsafe { self.write_state(i, |s| V::deserialize(c, data, size, s)) };
        self.tally.states_read += usize::from(status == OK);
        status
    }

    /// Some names, known or not, null now and then; the categories the FMU logs
    /// change as the host asked when the call succeeds, and only then.
    unsafe fn set_debug_logging(&mut self, i: usize, c: Handle) -> Status {
        let on = self.rng.one_in(2);
        let n = self.rng.below(4);
        let mut names: Vec<&CStr> = (0..n).map(|_| self.rng.pick(&CATEGORIES)).collect();
        let mut pointers: Vec<*const c_char> = names.iter().map(|n| n.as_ptr()).collect();
        if n > 0 && self.rng.one_in(16) {
            pointers[0] = null();
            names.clear();
        }
        let array = if n > 0 && self.rng.one_in(16) {
            null()
        } else {
            pointers.as_ptr()
        };
        let status = unsafe { V::set_debug_logging(c, on, n, array) };
        let known: Option<Vec<usize>> = names
            .iter()
            .map(|name| CATEGORIES[..4].iter().position(|k| k == name))
            .collect();
        let expected = match known {
            Some(known) if names.len() == n && !array.is_null() && !c.is_null() => {
                let categories = &mut self.slots[i].categories;
                if n == 0 {
                    *categories = [on; 4];
                }
                known.into_iter().for_each(|k| categories[k] = on);
                OK
            }
            _ => ERROR,
        };
        if status != expected {
            self.violation(i, format!("set debug logging of {names:?}: {status}"));
        }
        status
    }

    /// An instantiation: now and then a wrong one first, which must be refused with
    /// a message; then a right one, with a logger on most.
    fn instantiate(&mut self) -> Slot {
        if self.rng.one_in(3) {
            let flaw = 1 + self.rng.below(V::FLAWS);
            let log = V::LOGS.then(Log::default);
            let c = unsafe { V::instantiate(flaw, self.rng.one_in(2), self.rng.one_in(2), log.as_ref()) };
            assert!(c.is_null(), "{}: instantiation flaw {flaw} was accepted", V::NAME);
            if let Some(log) = log {
                assert!(
                    log.messages.get() > 0,
                    "{}: flaw {flaw} refused without a message",
                    V::NAME
                );
                self.tally.messages += log.messages.get();
                self.tally.violations.extend(log.faults.take());
            }
            self.tally.refused_instantiations += 1;
        }
        let logging_on = self.rng.one_in(2);
        let early_return = V::EARLY_RETURN && self.rng.one_in(2);
        let log = (V::LOGS && !self.rng.one_in(3)).then(|| Box::new(Log::default()));
        let c = unsafe { V::instantiate(0, logging_on, early_return, log.as_deref()) };
        assert!(!c.is_null(), "{}: a right instantiation was refused", V::NAME);
        Slot {
            c,
            log,
            early_return,
            fell: false,
            categories: [logging_on, logging_on, true, false],
            trace: Vec::new(),
        }
    }

    /// Frees the instance behind its logger (and after its states).
    fn retire(&mut self, slot: Slot) {
        unsafe { (V::FREE_INSTANCE)(slot.c) };
        if let Some(log) = slot.log {
            self.tally.messages += log.messages.get();
            let faults = log.faults.take();
            let trace = &slot.trace;
            let faults = faults
                .into_iter()
                .map(|f| format!("{}: bad message {f} (last calls {trace:?})", V::NAME));
            self.tally.violations.extend(faults);
        }
    }

    /// Slot `i`'s instance is freed, with its states, and a new one takes its place:
    /// the old pointer is never used again.
    fn replace(&mut self, i: usize) {
        self.free_states_of(i);
        let new = self.instantiate();
        let old = std::mem::replace(&mut self.slots[i], new);
        self.retire(old);
    }
}

fn report(tally: &Tally, name: &str) {
    let [ok, warning, discard, error, fatal] = tally.statuses;
    println!(
        "{name}: {} calls: {ok} OK, {warning} warning, {discard} discard, {error} error, {fatal} fatal; \
         {} steps walked, {} falls, {} refused instantiations, {} states taken, {} read from bytes, \
         {} messages logged ({} refusals checked for theirs), {} panics caught at the boundary",
        tally.calls,
        tally.steps,
        tally.falls,
        tally.refused_instantiations,
        tally.states_taken,
        tally.states_read,
        tally.messages,
        tally.refusals_heard,
        tally.caught_panics.len()
    );
    for (call, statuses) in &tally.by_call {
        println!("  {call}: {statuses:?}");
    }
    assert!(
        tally.violations.is_empty(),
        "{name}:\n{}",
        tally.violations.join("\n")
    );
    assert!(
        tally.caught_panics.is_empty(),
        "{name}: panics inside the FMU (caught, but an invariant broke):\n{}",
        tally.caught_panics.join("\n")
    );
    assert!(
        tally.statuses[OK as usize] > 10_000 && tally.statuses[ERROR as usize] > 10_000,
        "both successes and refusals: {:?}",
        tally.statuses
    );
    assert!(tally.steps > 500, "the instances walk: {} steps", tally.steps);
}

#[test]
fn random_fmi2_calls_return_a_status_and_keep_the_standard() {
    let tally = Driver::<Fmi2>::new(0x9e37_79b9_7f4a_7c15, 3).run(CALLS);
    report(&tally, Fmi2::NAME);
}

#[test]
fn random_fmi3_calls_return_a_status_and_keep_the_standard() {
    let tally = Driver::<Fmi3>::new(0x2545_f491_4f6c_dd1d, 4).run(CALLS);
    report(&tally, Fmi3::NAME);
    assert!(tally.messages > 0, "the loggers were called");
}

//! The cost of one 1 ms `fmi2DoStep` of several FMU builds, measured in one run as
//! ratios to the first: `cargo run --release -p walker3d_fmu --example dostep_ab --
//! A.fmu B.fmu ...` (benches/compare_revisions.sh builds an older revision's FMU to
//! set beside the current one). Each FMU's binary is loaded from its archive; one
//! instance of each walks 2 s, then the instances take turns, 1000 steps each per
//! round, over many rounds, so that a disturbance of the machine falls on all of them
//! alike. Reported: the median over rounds of the CPU time per step (the thread's
//! CPU clock), and its ratio to the first FMU's. `--rounds 1 --only K` steps FMU K
//! alone, for `valgrind --tool=callgrind --toggle-collect=fmi2DoStep`.

use std::ffi::{c_char, c_int, c_void, CString};
use std::io::Read;
use std::path::{Path, PathBuf};

use walker3d_fmu::fmi2::Fmi2CallbackFunctions;

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Fmi2CallbackFunctions,
    c_int,
    c_int,
) -> *mut c_void;
type Setup = unsafe extern "C" fn(*mut c_void, c_int, f64, f64, c_int, f64) -> c_int;
type Lifecycle = unsafe extern "C" fn(*mut c_void) -> c_int;
type DoStep = unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int;

/// One FMU's binary, loaded, and an instance of it walking.
struct Build {
    name: String,
    _library: libloading::Library,
    do_step: DoStep,
    instance: *mut c_void,
    time: f64,
}

/// The model description and the FMI 2.0 binary of an FMU archive; the binary is
/// written to `dir` (each build under its own name, so that both can be loaded).
fn unpack(fmu: &Path, dir: &Path, k: usize) -> (String, PathBuf) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).expect("the FMU opens")).expect("a zip");
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .expect("modelDescription.xml")
        .read_to_string(&mut xml)
        .expect("readable XML");
    let mut binary = Vec::new();
    zip.by_name("binaries/linux64/walker3d.so")
        .expect("an FMI 2.0 binary")
        .read_to_end(&mut binary)
        .expect("readable binary");
    let path = dir.join(format!("walker3d-{k}.so"));
    std::fs::write(&path, binary).expect("the binary is written");
    (xml, path)
}

fn guid(xml: &str) -> String {
    let start = xml.find("guid=\"").expect("a GUID") + 6;
    xml[start..].split('"').next().expect("a quoted GUID").to_owned()
}

fn thread_cpu_ns() -> u64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    let mut ts = Timespec { tv_sec: 0, tv_nsec: 0 };
    unsafe { clock_gettime(3, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

fn load(fmu: &Path, dir: &Path, k: usize, callbacks: &Fmi2CallbackFunctions) -> Build {
    let (xml, binary) = unpack(fmu, dir, k);
    let library = unsafe { libloading::Library::new(&binary) }.expect("the binary loads");
    unsafe {
        let instantiate: Instantiate = *library.get(b"fmi2Instantiate").expect("fmi2Instantiate");
        let setup: Setup = *library.get(b"fmi2SetupExperiment").expect("fmi2SetupExperiment");
        let enter: Lifecycle = *library
            .get(b"fmi2EnterInitializationMode")
            .expect("fmi2EnterInitializationMode");
        let exit: Lifecycle = *library
            .get(b"fmi2ExitInitializationMode")
            .expect("fmi2ExitInitializationMode");
        let do_step: DoStep = *library.get(b"fmi2DoStep").expect("fmi2DoStep");
        let (name, guid) = (CString::new("walker").unwrap(), CString::new(guid(&xml)).unwrap());
        let instance = instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), callbacks, 0, 0);
        assert!(!instance.is_null(), "{} instantiates", fmu.display());
        assert_eq!(setup(instance, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(enter(instance), 0);
        assert_eq!(exit(instance), 0);
        let mut build = Build {
            name: fmu.display().to_string(),
            _library: library,
            do_step,
            instance,
            time: 0.0,
        };
        build.steps(2000);
        build
    }
}

impl Build {
    fn steps(&mut self, n: usize) {
        for _ in 0..n {
            let status = unsafe { (self.do_step)(self.instance, self.time, 1e-3, 1) };
            assert_eq!(status, 0, "{} stepped at {} s", self.name, self.time);
            self.time += 1e-3;
        }
    }
}

fn main() {
    let mut fmus = Vec::new();
    let (mut rounds, mut only) = (400usize, None);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--rounds" => rounds = args.next().and_then(|x| x.parse().ok()).expect("--rounds N"),
            "--only" => only = args.next().and_then(|x| x.parse::<usize>().ok()),
            "--bench" => {}
            path => fmus.push(PathBuf::from(path)),
        }
    }
    assert!(!fmus.is_empty(), "usage: dostep_ab A.fmu [B.fmu ...] [--rounds N] [--only K]");
    let dir = std::env::temp_dir().join(format!("walker3d-dostep-ab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let callbacks = Fmi2CallbackFunctions::silent();
    let mut builds: Vec<Build> = fmus
        .iter()
        .enumerate()
        .filter(|(k, _)| only.is_none_or(|o| o == *k))
        .map(|(k, f)| load(f, &dir, k, &callbacks))
        .collect();
    const PER_ROUND: usize = 1000;
    let mut per_step: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); builds.len()];
    for _ in 0..rounds {
        for (b, times) in builds.iter_mut().zip(&mut per_step) {
            let start = thread_cpu_ns();
            b.steps(PER_ROUND);
            times.push((thread_cpu_ns() - start) as f64 / PER_ROUND as f64);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let medians: Vec<f64> = per_step.iter_mut().map(median).collect();
    println!("fmi2DoStep, 1 ms steps, median CPU time per step over {rounds} rounds of {PER_ROUND}:");
    for (b, m) in builds.iter().zip(&medians) {
        println!("  {:.3} µs  ratio {:.3}  {}", m / 1e3, m / medians[0], b.name);
    }
    std::fs::remove_dir_all(&dir).ok();
}

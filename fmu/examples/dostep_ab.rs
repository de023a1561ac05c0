//! The cost of one 1 ms `fmi2DoStep` of several FMU builds, measured in one run as
//! ratios to the first: `cargo run --release -p walker3d_fmu --example dostep_ab --
//! A.fmu B.fmu ...` (benches/compare_revisions.sh builds an older revision's FMU to
//! set beside the current one). Each FMU's binary is loaded from its archive; one
//! instance of each walks 2 s, then the instances take turns, 1000 steps each per
//! round, over many rounds, so that a disturbance of the machine falls on all of them
//! alike. Reported: the median over rounds of the CPU time per step (the thread's
//! CPU clock), and its ratio to the first FMU's. `--read` reads the 13 outputs a
//! structural host reads after every step; `--rounds 1 --only K` steps FMU K alone,
//! for `valgrind --tool=callgrind --toggle-collect=fmi2DoStep`.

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
type GetReal = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64) -> c_int;

/// What a structural host reads after each step: the forces and contact points.
const HOST_READS: [&str; 13] = [
    "Fx", "Fy", "Fz", "Fx_left", "Fy_left", "Fz_left", "Fx_right", "Fy_right", "Fz_right", "px_left",
    "py_left", "px_right", "py_right",
];

/// One FMU's binary, loaded, and an instance of it walking.
struct Build {
    name: String,
    _library: libloading::Library,
    do_step: DoStep,
    get_real: GetReal,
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

/// The benchmarks' CPU clock of the calling thread (only its `thread_cpu_ns` is used
/// here).
#[path = "../../benches/cpu_time/mod.rs"]
#[allow(dead_code, unused_macros, unused_imports)]
mod cpu_time;
use cpu_time::thread_cpu_ns;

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
        let get_real: GetReal = *library.get(b"fmi2GetReal").expect("fmi2GetReal");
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
            get_real,
            instance,
            time: 0.0,
        };
        build.steps(2000, None);
        build
    }
}

impl Build {
    /// `n` steps, each followed by a read of `reads` if given.
    fn steps(&mut self, n: usize, reads: Option<&[u32]>) {
        let mut values = [0.0; HOST_READS.len()];
        for _ in 0..n {
            let status = unsafe { (self.do_step)(self.instance, self.time, 1e-3, 1) };
            assert_eq!(status, 0, "{} stepped at {} s", self.name, self.time);
            self.time += 1e-3;
            if let Some(vr) = reads {
                let status =
                    unsafe { (self.get_real)(self.instance, vr.as_ptr(), vr.len(), values.as_mut_ptr()) };
                assert_eq!(status, 0, "{} read its outputs", self.name);
                std::hint::black_box(&values);
            }
        }
    }
}

fn main() {
    let mut fmus = Vec::new();
    let (mut rounds, mut only, mut read) = (400usize, None, false);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--rounds" => rounds = args.next().and_then(|x| x.parse().ok()).expect("--rounds N"),
            "--only" => only = args.next().and_then(|x| x.parse::<usize>().ok()),
            "--read" => read = true,
            "--bench" => {}
            path => fmus.push(PathBuf::from(path)),
        }
    }
    assert!(
        !fmus.is_empty(),
        "usage: dostep_ab A.fmu [B.fmu ...] [--rounds N] [--only K] [--read]"
    );
    // The value references of the host's reads (the same in every revision so far).
    let reads: Vec<u32> = HOST_READS
        .iter()
        .map(|n| walker3d::variables::value_reference(n).expect("a host output"))
        .collect();
    let reads = read.then_some(reads.as_slice());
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
            b.steps(PER_ROUND, reads);
            times.push((thread_cpu_ns() - start) as f64 / PER_ROUND as f64);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let medians: Vec<f64> = per_step.iter_mut().map(median).collect();
    let what = if read {
        " + fmi2GetReal of the host's 13 outputs"
    } else {
        ""
    };
    println!("fmi2DoStep{what}, 1 ms steps, median CPU time per step over {rounds} rounds of {PER_ROUND}:");
    for (b, m) in builds.iter().zip(&medians) {
        println!("  {:.3} µs  ratio {:.3}  {}", m / 1e3, m / medians[0], b.name);
    }
    std::fs::remove_dir_all(&dir).ok();
}

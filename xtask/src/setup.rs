//! `cargo xtask setup`: installs what the build and the tests need, idempotently.
//!
//! - Debian packages through `apt-get` when missing: `libclang-dev` (bindgen in `fmi-sys`),
//!   `fonts-dejavu-core` (the font the plots render with, [`FONT_PATH`]), `python3-venv`,
//!   `libtbb12` (the ecos engine of the tests), `pkg-config` and `libzstd-dev` (the test
//!   build links the system's zstd, see [`crate::test_build::cargo`]), and `slurm-wlm` with
//!   `munge` (the local Slurm cluster of the `slurm` test stage,
//!   `scripts/slurm/start-local-cluster.sh`).
//! - A Python venv at `.venv/` with the exact versions pinned in [`REQUIREMENTS`]. It is
//!   rebuilt from scratch only when that file differs from the copy stored in the venv.
//!
//! `cargo xtask demo` runs [`ensure_build_packages`], the part a build and the plots need
//! (libclang and the font), with the same checks and the same `apt-get` call, so the demo
//! works on a fresh machine before or after `setup`.

use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The TrueType font the plots load (from `fonts-dejavu-core`).
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// Pinned Python requirements of the FMPy tests, relative to the workspace root.
pub const REQUIREMENTS: &str = "tests/requirements.txt";
/// The venv directory, relative to the workspace root.
pub const VENV_DIR: &str = ".venv";
/// Copy of the requirements the venv was built from, inside the venv.
const STAMP: &str = "ilcosim-requirements.txt";

/// What `setup` leaves behind for later stages.
#[derive(Clone, Debug)]
pub struct Ready {
    /// The venv's Python interpreter (absolute path).
    pub python: PathBuf,
}

/// Installs every missing prerequisite and returns where the venv's Python is.
pub fn run(ws: &Workspace) -> Result<Ready> {
    ensure_system_packages(Scope::Tests)?;
    let python = ensure_venv(&ws.root)?;
    Ok(Ready { python })
}

/// Installs, when missing, the Debian packages that building the workspace and rendering
/// its plots need (what `cargo xtask demo` needs), but not those of the Python tests.
pub fn ensure_build_packages() -> Result<()> {
    ensure_system_packages(Scope::Build)
}

/// Which commands a system package serves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Scope {
    /// Building the workspace and running its binaries (the demo).
    Build,
    /// Additionally the Python tests (`setup`, `test`).
    Tests,
}

/// A Debian package the project needs, with the check that tells whether it is present.
struct SystemNeed {
    package: &'static str,
    why: &'static str,
    present: fn() -> bool,
    /// The narrowest scope that needs it: a `Build` need is also a `Tests` need.
    scope: Scope,
}

const SYSTEM_NEEDS: [SystemNeed; 8] = [
    SystemNeed {
        package: "libclang-dev",
        why: "bindgen in the fmi-sys build script loads libclang",
        present: libclang_present,
        scope: Scope::Build,
    },
    SystemNeed {
        package: "fonts-dejavu-core",
        why: "plots render text with /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        present: font_present,
        scope: Scope::Build,
    },
    SystemNeed {
        package: "python3-venv",
        why: "the FMPy tests run in a venv made by `python3 -m venv`",
        present: python_venv_present,
        scope: Scope::Tests,
    },
    SystemNeed {
        package: "libtbb12",
        why: "the ecos co-simulation engine (ecospy) of the FMPy tests links libtbb.so.12",
        present: tbb_present,
        scope: Scope::Tests,
    },
    SystemNeed {
        package: "pkg-config",
        why: "the test build links the system's libzstd (rust-fmi's zip), found by pkg-config",
        present: || programs_present(&["pkg-config"]),
        scope: Scope::Tests,
    },
    SystemNeed {
        package: "libzstd-dev",
        why: "the test build links it instead of compiling zstd's C sources (ZSTD_SYS_USE_PKG_CONFIG)",
        present: || {
            Path::new("/usr/lib/x86_64-linux-gnu/libzstd.a").is_file()
                && Path::new("/usr/include/zstd.h").is_file()
        },
        scope: Scope::Tests,
    },
    SystemNeed {
        package: "slurm-wlm",
        why: "the slurm test stage runs a local cluster (slurmctld, slurmd; sbatch, squeue, ...)",
        present: || programs_present(&SLURM_PROGRAMS),
        scope: Scope::Tests,
    },
    SystemNeed {
        package: "munge",
        why: "the local Slurm cluster authenticates with munged",
        present: || programs_present(&MUNGE_PROGRAMS),
        scope: Scope::Tests,
    },
];

/// What `scripts/slurm/start-local-cluster.sh` and the Slurm tests run from `slurm-wlm`.
const SLURM_PROGRAMS: [&str; 7] = [
    "slurmctld",
    "slurmd",
    "sbatch",
    "squeue",
    "scancel",
    "scontrol",
    "sinfo",
];
/// What the start script runs from `munge`.
const MUNGE_PROGRAMS: [&str; 4] = ["munged", "mungekey", "munge", "unmunge"];

/// The needs of `scope`, in [`SYSTEM_NEEDS`] order.
fn needs(scope: Scope) -> impl Iterator<Item = &'static SystemNeed> {
    SYSTEM_NEEDS.iter().filter(move |n| n.scope <= scope)
}

fn ensure_system_packages(scope: Scope) -> Result<()> {
    let missing: Vec<&SystemNeed> = needs(scope).filter(|n| !(n.present)()).collect();
    if missing.is_empty() {
        let names: Vec<&str> = needs(scope).map(|n| n.package).collect();
        eprintln!("setup: system packages present ({})", names.join(", "));
        return Ok(());
    }
    let packages: Vec<&str> = missing.iter().map(|n| n.package).collect();
    for need in &missing {
        eprintln!("setup: {} is missing: {}", need.package, need.why);
    }
    apt_install(&packages)?;
    let still: Vec<&str> = missing
        .iter()
        .filter(|n| !(n.present)())
        .map(|n| n.package)
        .collect();
    if !still.is_empty() {
        bail!(
            "apt-get installed {} but the check still fails for {}",
            packages.join(" "),
            still.join(" ")
        );
    }
    Ok(())
}

/// `apt-get install -y` of `packages`; runs `apt-get update` first only when the package
/// lists are empty, or after a failed install before the one retry.
fn apt_install(packages: &[&str]) -> Result<()> {
    use std::os::unix::fs::MetadataExt;
    let uid = fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
    if uid != 0 {
        bail!(
            "missing system packages and not running as root: run `sudo apt-get install -y {}`",
            packages.join(" ")
        );
    }
    let apt = |args: &[&str]| {
        let mut cmd = Command::new("apt-get");
        cmd.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        cmd
    };
    let mut install = apt(&["install", "-y", "--no-install-recommends"]);
    install.args(packages);
    if !apt_lists_present(Path::new("/var/lib/apt/lists")) {
        util::run(&mut apt(&["update"]))?;
        return util::run(&mut install);
    }
    if util::run(&mut install).is_ok() {
        return Ok(());
    }
    eprintln!("setup: install failed, refreshing the package lists and retrying");
    util::run(&mut apt(&["update"]))?;
    util::run(&mut install)
}

/// True when `dir` holds at least one downloaded package list.
fn apt_lists_present(dir: &Path) -> bool {
    fs::read_dir(dir).is_ok_and(|entries| {
        entries
            .flatten()
            .any(|e| e.file_name().to_string_lossy().contains("_Packages"))
    })
}

/// Whether a development libclang (what clang-sys looks for) is installed: `$LIBCLANG_PATH`
/// or the usual library directories hold `libclang.so` or `libclang-<version>.so`.
fn libclang_present() -> bool {
    let mut dirs: Vec<PathBuf> = std::env::var_os("LIBCLANG_PATH")
        .map(|p| vec![PathBuf::from(p)])
        .unwrap_or_default();
    dirs.extend(
        ["/usr/lib", "/usr/lib64", "/usr/local/lib"]
            .iter()
            .map(PathBuf::from),
    );
    if let Ok(entries) = fs::read_dir("/usr/lib") {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("llvm-") {
                dirs.push(entry.path().join("lib"));
            } else if name.ends_with("-linux-gnu") {
                dirs.push(entry.path());
            }
        }
    }
    dirs.iter().any(|dir| {
        fs::read_dir(dir).is_ok_and(|entries| {
            entries
                .flatten()
                .any(|e| is_dev_libclang(&e.file_name().to_string_lossy()))
        })
    })
}

/// `libclang.so` or `libclang-14.so` / `libclang-14.0.6.so`: the names only the `-dev`
/// packages install (the runtime package has just `libclang-14.so.1` and the like).
fn is_dev_libclang(name: &str) -> bool {
    match name
        .strip_prefix("libclang")
        .and_then(|s| s.strip_suffix(".so"))
    {
        Some("") => true,
        Some(version) => version
            .strip_prefix('-')
            .is_some_and(|v| !v.is_empty() && v.chars().all(|c| c.is_ascii_digit() || c == '.')),
        None => false,
    }
}

/// Whether `libtbb.so.12` is in `/usr/lib` or one of its `*-linux-gnu` directories.
fn tbb_present() -> bool {
    let mut dirs = vec![PathBuf::from("/usr/lib")];
    if let Ok(entries) = fs::read_dir("/usr/lib") {
        dirs.extend(
            entries
                .flatten()
                .filter(|e| e.file_name().to_string_lossy().ends_with("-linux-gnu"))
                .map(|e| e.path()),
        );
    }
    dirs.iter().any(|dir| dir.join("libtbb.so.12").exists())
}

fn font_present() -> bool {
    Path::new(FONT_PATH).is_file()
}

/// Whether every one of `programs` is an executable file in a directory of `$PATH` or in
/// `/usr/sbin` and `/sbin` (where Debian puts the daemons, outside a user's usual `PATH`).
fn programs_present(programs: &[&str]) -> bool {
    let mut dirs: Vec<PathBuf> = std::env::var_os("PATH")
        .map(|path| std::env::split_paths(&path).collect())
        .unwrap_or_default();
    dirs.extend(["/usr/sbin", "/sbin"].iter().map(PathBuf::from));
    programs
        .iter()
        .all(|program| dirs.iter().any(|dir| is_executable(&dir.join(program))))
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

fn python_venv_present() -> bool {
    util::succeeds(Command::new("python3").args(["-c", "import venv, ensurepip"]))
}

/// Whether the venv must be (re)built for `requirements`.
#[derive(Debug, PartialEq, Eq)]
enum VenvState {
    /// Interpreter present and built from exactly these requirements.
    UpToDate,
    /// No venv, a broken one, or one built from other requirements.
    Stale,
}

fn venv_state(venv: &Path, requirements: &str) -> VenvState {
    let python_ok = venv_python(venv).is_file();
    let stamp_ok = fs::read_to_string(venv.join(STAMP)).is_ok_and(|s| s == requirements);
    if python_ok && stamp_ok {
        VenvState::UpToDate
    } else {
        VenvState::Stale
    }
}

fn venv_python(venv: &Path) -> PathBuf {
    venv.join("bin").join("python")
}

/// Makes sure `<root>/.venv` matches the pinned requirements; returns its Python.
fn ensure_venv(root: &Path) -> Result<PathBuf> {
    let req_path = root.join(REQUIREMENTS);
    let requirements = fs::read_to_string(&req_path)
        .with_context(|| format!("cannot read {}", req_path.display()))?;
    let venv = root.join(VENV_DIR);
    let python = venv_python(&venv);
    if venv_state(&venv, &requirements) == VenvState::UpToDate {
        eprintln!(
            "setup: venv {} up to date with {REQUIREMENTS}",
            venv.display()
        );
        return Ok(python);
    }
    let started = Instant::now();
    remove_old_venv(&venv)?;
    eprintln!(
        "setup: creating venv {} from {REQUIREMENTS}",
        venv.display()
    );
    util::run(Command::new("python3").arg("-m").arg("venv").arg(&venv))?;
    util::run(
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--no-input"])
            .args(["--disable-pip-version-check", "--only-binary=:all:", "-r"])
            .arg(&req_path),
    )?;
    util::run(Command::new(&python).args([
        "-c",
        "import fmpy, pythonfmu, pytest, numpy, scipy, ecospy, fmu_manipulation_toolbox",
    ]))
    .context("the venv was built but its packages do not import")?;
    util::write_atomic(&venv.join(STAMP), requirements.as_bytes())?;
    eprintln!(
        "setup: venv ready in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    Ok(python)
}

/// Removes a stale venv, refusing to delete a directory that is not one.
fn remove_old_venv(venv: &Path) -> Result<()> {
    if !venv.exists() && venv.symlink_metadata().is_err() {
        return Ok(());
    }
    let empty = fs::read_dir(venv).is_ok_and(|mut e| e.next().is_none());
    if !empty && !venv.join("pyvenv.cfg").is_file() {
        bail!(
            "{} exists but is not a Python venv (no pyvenv.cfg); move it away and rerun",
            venv.display()
        );
    }
    fs::remove_dir_all(venv).with_context(|| format!("cannot remove {}", venv.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::testutil::Scratch;

    #[test]
    fn dev_libclang_names() {
        for yes in ["libclang.so", "libclang-14.so", "libclang-14.0.6.so"] {
            assert!(is_dev_libclang(yes), "{yes}");
        }
        for no in [
            "libclang.so.1",
            "libclang-14.so.1",
            "libclang-cpp.so",
            "libclang-.so",
            "libclangBasic.a",
            "libc.so",
        ] {
            assert!(!is_dev_libclang(no), "{no}");
        }
    }

    #[test]
    fn programs_are_found_on_the_path_and_in_sbin() {
        assert!(programs_present(&["sh"]), "sh is on every PATH");
        assert!(!programs_present(&["sh", "no-such-program-ilcosim"]));
        let dir = Scratch::new();
        let file = dir.path().join("plain.txt");
        fs::write(&file, "").unwrap();
        assert!(!is_executable(&file), "not executable");
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(&file, fs::Permissions::from_mode(0o755)).unwrap();
        assert!(is_executable(&file));
        assert!(!is_executable(dir.path()), "a directory is no program");
    }

    #[test]
    fn the_demo_installs_the_build_needs_and_setup_all() {
        let names = |scope| needs(scope).map(|n| n.package).collect::<Vec<_>>();
        assert_eq!(names(Scope::Build), ["libclang-dev", "fonts-dejavu-core"]);
        let all: Vec<&str> = SYSTEM_NEEDS.iter().map(|n| n.package).collect();
        assert_eq!(names(Scope::Tests), all);
    }

    #[test]
    fn apt_lists_detection() {
        let dir = Scratch::new();
        assert!(!apt_lists_present(dir.path()));
        fs::write(dir.path().join("lock"), "").unwrap();
        assert!(!apt_lists_present(dir.path()));
        fs::write(
            dir.path()
                .join("deb.debian.org_debian_dists_bookworm_main_binary-amd64_Packages.lz4"),
            "",
        )
        .unwrap();
        assert!(apt_lists_present(dir.path()));
        assert!(!apt_lists_present(&dir.path().join("missing")));
    }

    /// Builds the shape of a finished venv without running Python.
    fn fake_venv(venv: &Path, requirements: &str) {
        fs::create_dir_all(venv.join("bin")).unwrap();
        fs::write(venv.join("pyvenv.cfg"), "home = /usr/bin\n").unwrap();
        fs::write(venv_python(venv), "").unwrap();
        fs::write(venv.join(STAMP), requirements).unwrap();
    }

    #[test]
    fn venv_rebuilt_only_when_requirements_change() {
        let dir = Scratch::new();
        let venv = dir.path().join(".venv");
        let req = "fmpy==0.3.32\n";
        assert_eq!(venv_state(&venv, req), VenvState::Stale, "no venv yet");
        fake_venv(&venv, req);
        assert_eq!(venv_state(&venv, req), VenvState::UpToDate);
        assert_eq!(venv_state(&venv, req), VenvState::UpToDate, "idempotent");
        assert_eq!(venv_state(&venv, "fmpy==0.3.31\n"), VenvState::Stale);
        fs::remove_file(venv_python(&venv)).unwrap();
        assert_eq!(venv_state(&venv, req), VenvState::Stale, "broken venv");
    }

    #[test]
    fn only_venvs_are_removed() {
        let dir = Scratch::new();
        let venv = dir.path().join(".venv");
        remove_old_venv(&venv).unwrap();
        fake_venv(&venv, "x");
        remove_old_venv(&venv).unwrap();
        assert!(!venv.exists());
        fs::create_dir_all(&venv).unwrap();
        remove_old_venv(&venv).unwrap();
        assert!(!venv.exists(), "an empty directory is removed");
        fs::create_dir_all(&venv).unwrap();
        fs::write(venv.join("precious.txt"), "keep").unwrap();
        let err = remove_old_venv(&venv).unwrap_err().to_string();
        assert!(err.contains("is not a Python venv"), "{err}");
        assert!(venv.join("precious.txt").is_file());
    }
}

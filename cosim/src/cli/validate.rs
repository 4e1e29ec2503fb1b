//! `cosim validate FMU`: every rule of FMI 2.0 that the FMU's model description breaks, as
//! `fmpy validate` lists its problems, each marked as an error (cosim refuses the FMU) or a
//! warning (cosim runs it; `--strict` refuses it), and whether the FMU opens, judged from
//! its files (the library is read as an ELF file and never loaded: validating an untrusted
//! FMU runs none of its code). The exit status is 0 without findings and 1 with any.

use clap::Args;
use fmi_import::validate;
use model_description::Severity;
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `cosim validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// The FMU (.fmu file).
    fmu: PathBuf,
}

/// Whether `cosim validate` found nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// No finding, and the FMU opens.
    Clean,
    /// At least one finding, or the FMU does not open.
    Findings,
}

/// Prints the findings of `args.fmu` to stdout; errors are what stops the reading.
pub fn run(args: &ValidateArgs) -> anyhow::Result<Verdict> {
    let validation = validate(&args.fmu)?;
    let mut out = String::new();
    let (mut errors, mut warnings) = (0, 0);
    for finding in &validation.findings {
        match finding.severity() {
            Severity::Refuse => errors += 1,
            Severity::Warn => warnings += 1,
        }
        let _ = writeln!(out, "{}: {finding}", finding.severity().as_str());
    }
    if let Some(error) = &validation.open_error {
        errors += 1;
        let _ = writeln!(out, "error: the FMU does not open: {error}");
    }
    let verdict = if errors + warnings == 0 {
        let _ = writeln!(out, "No problems found.");
        Verdict::Clean
    } else {
        let _ = writeln!(
            out,
            "{} problems were found: {errors} errors (cosim refuses the FMU), {warnings} \
             warnings (cosim runs it, cosim simulate --strict refuses it); {}",
            errors + warnings,
            if validation.opens() {
                "cosim simulate runs it"
            } else {
                "cosim simulate refuses it"
            }
        );
        Verdict::Findings
    };
    print!("{out}");
    Ok(verdict)
}

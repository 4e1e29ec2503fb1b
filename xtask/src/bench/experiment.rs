//! The FMU's default experiment, read from the modelDescription.xml in its archive.

use anyhow::{Context, Result};
use std::io::Read;
use std::path::Path;

/// The `stepSize` of the `DefaultExperiment` in a modelDescription.xml.
fn default_step(xml: &str) -> Result<f64> {
    let element = xml
        .split("<DefaultExperiment")
        .nth(1)
        .and_then(|rest| rest.split('>').next())
        .context("the model description has no DefaultExperiment")?;
    let value = element
        .split("stepSize=\"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .context("the DefaultExperiment has no stepSize")?;
    value
        .parse()
        .ok()
        .filter(|h: &f64| h.is_finite() && *h > 0.0)
        .with_context(|| {
            format!("the DefaultExperiment's stepSize `{value}` is not a positive number")
        })
}

/// The default communication step of the FMU at `fmu` (its modelDescription.xml).
pub(super) fn fmu_default_step(fmu: &Path) -> Result<f64> {
    let file =
        std::fs::File::open(fmu).with_context(|| format!("cannot open {}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .with_context(|| format!("{} is no zip archive", fmu.display()))?;
    let mut xml = String::new();
    archive
        .by_name("modelDescription.xml")
        .with_context(|| format!("{} has no modelDescription.xml", fmu.display()))?
        .read_to_string(&mut xml)
        .with_context(|| format!("cannot read the modelDescription.xml of {}", fmu.display()))?;
    default_step(&xml).with_context(|| fmu.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_step_is_read_from_the_default_experiment() {
        let xml = r#"<fmiModelDescription><CoSimulation/>
            <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/></fmiModelDescription>"#;
        assert_eq!(default_step(xml).unwrap(), 1e-3);
        for (xml, expected) in [
            ("<fmiModelDescription/>", "no DefaultExperiment"),
            ("<DefaultExperiment stopTime=\"1\"/>", "no stepSize"),
            (
                "<DefaultExperiment stepSize=\"-1\"/>",
                "`-1` is not a positive",
            ),
            ("<DefaultExperiment/><X stepSize=\"1\"/>", "no stepSize"),
        ] {
            let err = default_step(xml).unwrap_err().to_string();
            assert!(err.contains(expected), "{xml}: {err}");
        }
    }
}

//! `twolinkarm-files <out_dir>`: writes `<out_dir>/modelDescription.xml` and
//! `<out_dir>/documentation/index.html` of the TwoLinkArm FMU (the packaging step zips them
//! with the shared library).
//!
//! `generationDateAndTime` is the current UTC time, or `SOURCE_DATE_EPOCH` (seconds since
//! 1970) when set, for reproducible packages; it does not enter the GUID. Files are written
//! atomically (temporary file in the same directory, then rename).

use model_description::DateTime;
use plant_fmu::fmi::{description, documentation};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{SystemTime, UNIX_EPOCH};
use std::{env, fs};

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let [out_dir] = args.as_slice() else {
        eprintln!("usage: twolinkarm-files <out_dir>");
        return ExitCode::from(2);
    };
    match run(Path::new(out_dir)) {
        Ok(written) => {
            for path in written {
                println!("{}", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("twolinkarm-files: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let generated = generation_time()?;
    let xml = description::model_description(Some(generated))
        .to_xml()
        .map_err(|e| format!("cannot write the model description: {e}"))?;
    let xml_path = out_dir.join("modelDescription.xml");
    let doc_path = out_dir.join("documentation").join("index.html");
    write_atomically(&xml_path, xml.as_bytes())?;
    write_atomically(&doc_path, documentation::index_html().as_bytes())?;
    Ok(vec![xml_path, doc_path])
}

/// `SOURCE_DATE_EPOCH` or the current time, as an `xs:dateTime` in UTC.
fn generation_time() -> Result<DateTime, String> {
    let seconds = match env::var("SOURCE_DATE_EPOCH") {
        Ok(text) => text
            .trim()
            .parse::<u64>()
            .map_err(|_| format!("SOURCE_DATE_EPOCH = {text:?} is not a number of seconds"))?,
        Err(_) => SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_err(|_| "the system clock is before 1970".to_owned())?
            .as_secs(),
    };
    utc_date_time(seconds)
}

/// Converts seconds since 1970-01-01T00:00:00Z to a UTC date and time (proleptic Gregorian
/// calendar, days-to-civil conversion of H. Hinnant's `chrono`-compatible algorithms).
fn utc_date_time(seconds: u64) -> Result<DateTime, String> {
    let days = seconds / 86_400;
    let rem = seconds % 86_400;
    // Shift the epoch to 0000-03-01 so that leap days end each 400-year era.
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + u64::from(month <= 2);
    let narrow = |v: u64| u8::try_from(v).map_err(|_| format!("{seconds} s is out of range"));
    DateTime::utc(
        u16::try_from(year).map_err(|_| format!("{seconds} s is past year 65535"))?,
        narrow(month)?,
        narrow(day)?,
        narrow(rem / 3_600)?,
        narrow(rem % 3_600 / 60)?,
        narrow(rem % 60)?,
    )
    .map_err(|e| e.to_string())
}

/// Writes `bytes` to `path` atomically, creating its directory first.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create the directory of {}: {e}", path.display()))?;
    atomic_write::write_atomically(path, |out| out.write_all(bytes)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::utc_date_time;

    #[test]
    fn converts_known_instants() {
        // Instants whose calendar dates are known independently (epoch, a leap day, Y2K38).
        assert_eq!(utc_date_time(0).unwrap().as_str(), "1970-01-01T00:00:00Z");
        assert_eq!(
            utc_date_time(951_782_400).unwrap().as_str(),
            "2000-02-29T00:00:00Z"
        );
        assert_eq!(
            utc_date_time(2_147_483_647).unwrap().as_str(),
            "2038-01-19T03:14:07Z"
        );
    }
}

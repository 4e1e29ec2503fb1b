//! `ilccontroller-files <out_dir>`: writes `modelDescription.xml` of IlcController.fmu into
//! `out_dir` (atomically), for `cargo xtask fmu`.

use ilc_controller_fmu::description;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out_dir] = args.as_slice() else {
        eprintln!("usage: ilccontroller-files <out_dir>");
        return ExitCode::from(2);
    };
    match write(Path::new(out_dir)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("ilccontroller-files: {message}");
            ExitCode::FAILURE
        }
    }
}

fn write(out_dir: &Path) -> Result<(), String> {
    let xml = description::model_description()
        .to_xml()
        .map_err(|e| format!("cannot write the model description: {e}"))?;
    let path = out_dir.join("modelDescription.xml");
    atomic_write::write_atomically(&path, |out| out.write_all(xml.as_bytes()))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}", path.display());
    Ok(())
}

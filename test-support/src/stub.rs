//! "Stub": a minimal FMI 2.0 Co-Simulation FMU compiled from `csrc/stub_fmu.c` with the
//! system C compiler; compile-time switches make it misbehave in one way each
//! (`-DOMIT_fmi2DoStep`, ...).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::archive::{write_zip, Entry};

/// The GUID compiled into the Stub FMU.
pub const STUB_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

/// Compiles `stub_fmu.c` into a shared library with extra compiler arguments (e.g.
/// `-DOMIT_fmi2DoStep`) and returns its bytes.
pub fn compile_stub(extra: &[&str]) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("Stub.so");
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("csrc/stub_fmu.c");
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let status = Command::new(&compiler)
        .args(["-shared", "-fPIC", "-O1", "-Wall", "-Werror", "-o"])
        .arg(&out)
        .arg(&source)
        .args(extra)
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler '{compiler}': {e}"));
    assert!(status.success(), "compiling {} failed", source.display());
    std::fs::read(out).unwrap()
}

/// The default Stub library, compiled once per test binary.
pub fn stub_library() -> &'static [u8] {
    static LIBRARY: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LIBRARY.get_or_init(|| compile_stub(&[]))
}

/// The Stub FMU's modelDescription.xml with the given GUID and `CoSimulation` (or other
/// interface) element.
pub fn stub_description_with(guid: &str, interface: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stub" guid="{guid}">
  {interface}
  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="normal" value="1"/>
        <Item name="pending" value="2"/>
        <Item name="discard" value="3"/>
        <Item name="hang" value="4"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="1" min="0" max="10"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="log_width" valueReference="1" causality="parameter" variability="tunable"><Integer start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="live_states" valueReference="2" causality="local" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="0" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="stub"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// The `CoSimulation` element of the Stub FMU.
pub const STUB_CO_SIMULATION: &str = r#"<CoSimulation modelIdentifier="Stub" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canRunAsynchronuously="true"/>"#;

/// The Stub FMU's modelDescription.xml with its real GUID.
pub fn stub_description() -> String {
    stub_description_with(STUB_GUID, STUB_CO_SIMULATION)
}

/// Writes `dir/name` as an FMU with `description` and `library` as
/// `binaries/linux64/Stub.so`.
pub fn stub_fmu_with(dir: &Path, name: &str, description: &str, library: &[u8]) -> PathBuf {
    write_zip(
        dir,
        name,
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::Dir("binaries/"),
            Entry::Dir("binaries/linux64/"),
            Entry::File("binaries/linux64/Stub.so", library),
            Entry::Dir("resources/"),
            Entry::File("resources/data.txt", b"resource file"),
        ],
    )
}

/// Writes the working Stub FMU into `dir` and returns its path.
pub fn stub_fmu(dir: &Path) -> PathBuf {
    stub_fmu_with(dir, "Stub.fmu", &stub_description(), stub_library())
}

/// The modelDescription.xml of the Stub's two-joint "arm" (see `csrc/stub_fmu.c`): the
/// TwoLinkArm contract `cosim ilc` drives (inputs tau1, tau2; outputs q1, q2, dq1, dq2;
/// parameters q1_0, q2_0, dq1_0, dq2_0 and the enumeration friction_model, whose only
/// sound item is `normal`), with q'' = tau.
pub fn stub_arm_description() -> String {
    let real = |name: &str, vr: u32, kind: &str| {
        let attributes = match kind {
            "input" => r#"causality="input" variability="continuous""#,
            "output" => r#"causality="output" variability="continuous" initial="exact""#,
            _ => r#"causality="parameter" variability="fixed""#,
        };
        format!(
            r#"    <ScalarVariable name="{name}" valueReference="{vr}" {attributes}><Real start="0"/></ScalarVariable>
"#
        )
    };
    let mut variables = String::new();
    for (name, vr, kind) in [
        ("tau1", 10, "input"),
        ("tau2", 11, "input"),
        ("q1", 12, "output"),
        ("q2", 13, "output"),
        ("dq1", 14, "output"),
        ("dq2", 15, "output"),
        ("q1_0", 16, "parameter"),
        ("q2_0", 17, "parameter"),
        ("dq1_0", 18, "parameter"),
        ("dq2_0", 19, "parameter"),
    ] {
        variables.push_str(&real(name, vr, kind));
    }
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="StubArm" guid="{STUB_GUID}">
  {STUB_CO_SIMULATION}
  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="normal" value="1"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <ModelVariables>
{variables}    <ScalarVariable name="friction_model" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="6"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

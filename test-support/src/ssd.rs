//! SSP documents written by a test: SSD text, system directories and `.ssp` archives made
//! from them, and "Box", a model description (without binaries) with one variable for each
//! kind of connection the system checks distinguish.

use std::path::{Path, PathBuf};

use model_description::ModelDescription;

use crate::archive::{write_zip, Entry};
use crate::artifacts::workspace_root;

/// The bytes of `file` of the `examples/two_arms` system.
pub fn example(file: &str) -> Vec<u8> {
    std::fs::read(workspace_root().join("examples/two_arms").join(file)).unwrap()
}

/// The namespaces of an SSD root element.
pub const NAMESPACES: &str = concat!(
    r#"xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" "#,
    r#"xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" "#,
    r#"xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues""#
);

/// A complete SSD whose top-level system `top` has `content` (Connectors, Elements, ...),
/// followed by `after` (Units, DefaultExperiment, ...).
pub fn ssd(content: &str, after: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription version=\"1.0\" name=\"test\" {NAMESPACES}>\n<ssd:System name=\"top\">\n{content}\n</ssd:System>\n{after}\n</ssd:SystemStructureDescription>\n"
    )
}

/// `<ssd:Component>` from `source` with connectors `(name, kind)` and `extra` content
/// (ParameterBindings, Annotations) after them.
pub fn component(name: &str, source: &str, connectors: &[(&str, &str)], extra: &str) -> String {
    let connectors: String = connectors
        .iter()
        .map(|(n, k)| format!("<ssd:Connector name=\"{n}\" kind=\"{k}\"/>"))
        .collect();
    format!(
        "<ssd:Component name=\"{name}\" source=\"{source}\"><ssd:Connectors>{connectors}</ssd:Connectors>{extra}</ssd:Component>"
    )
}

/// `<ssd:Connection>` from `a.x` to `b.y`; an empty element name is the system.
pub fn connection(a: &str, x: &str, b: &str, y: &str) -> String {
    let element = |attr: &str, e: &str| {
        if e.is_empty() {
            String::new()
        } else {
            format!(" {attr}=\"{e}\"")
        }
    };
    format!(
        "<ssd:Connection{} startConnector=\"{x}\"{} endConnector=\"{y}\"/>",
        element("startElement", a),
        element("endElement", b)
    )
}

/// An inline `ParameterBinding` (with optional `prefix`) of `parameters`
/// (`<ssv:Parameter>` elements).
pub fn inline_binding(prefix: &str, parameters: &str) -> String {
    let prefix = if prefix.is_empty() {
        String::new()
    } else {
        format!(" prefix=\"{prefix}\"")
    };
    format!(
        "<ssd:ParameterBinding{prefix}><ssd:ParameterValues><ssv:ParameterSet version=\"1.0\" name=\"set\"><ssv:Parameters>{parameters}</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>"
    )
}

/// `<ssv:Parameter name><ssv:{ty} value unit?/></ssv:Parameter>`.
pub fn parameter(name: &str, ty: &str, value: &str, unit: Option<&str>) -> String {
    let unit = unit.map(|u| format!(" unit=\"{u}\"")).unwrap_or_default();
    format!("<ssv:Parameter name=\"{name}\"><ssv:{ty} value=\"{value}\"{unit}/></ssv:Parameter>")
}

/// A directory holding a system: `SystemStructure.ssd` and other files.
pub struct SystemDir {
    pub dir: tempfile::TempDir,
}

impl SystemDir {
    /// A new directory with `SystemStructure.ssd` = `ssd_text` and the `files`
    /// (relative path, content).
    pub fn new(ssd_text: &str, files: &[(&str, &[u8])]) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("SystemStructure.ssd"), ssd_text).unwrap();
        for (name, content) in files {
            let path = dir.path().join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, content).unwrap();
        }
        Self { dir }
    }

    /// The SSD file.
    pub fn ssd(&self) -> PathBuf {
        self.dir.path().join("SystemStructure.ssd")
    }

    /// The same files packed as `system.ssp` next to (not inside) the directory.
    pub fn pack(&self, into: &Path) -> PathBuf {
        let mut files = Vec::new();
        collect(self.dir.path(), &mut files);
        files.sort();
        let contents: Vec<(String, Vec<u8>)> = files
            .iter()
            .map(|p| {
                let name = p
                    .strip_prefix(self.dir.path())
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                (name, std::fs::read(p).unwrap())
            })
            .collect();
        let entries: Vec<Entry> = contents
            .iter()
            .map(|(name, bytes)| Entry::File(name, bytes))
            .collect();
        write_zip(into, "system.ssp", &entries)
    }
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// "Box": a Co-Simulation model description (1-based indices in brackets):
/// inputs u \[1\], v \[2\] (Real, m); outputs y \[3\] (depends on u), z \[4\] (on nothing),
/// w \[5\] (no dependencies attribute: on all inputs), n \[6\] (Integer), flag_out \[7\]
/// (Boolean), e \[8\] (Enumeration Mode); inputs ni \[9\] (Integer), bi \[10\] (Boolean), ei \[11\]
/// (Mode), eo \[12\] (Enumeration Other), speed \[13\] (m/s), mm \[14\] (mm); parameters k \[15\]
/// (m, 0..10), mode \[16\] (Mode), count \[17\], flag \[18\], label \[19\], km \[22\] (mm);
/// calculatedParameter cp \[20\]; local constant c \[21\].
pub const BOX: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Box" guid="{box}">
  <CoSimulation modelIdentifier="Box" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType>
    <SimpleType name="Other"><Enumeration><Item name="a" value="1"/><Item name="c" value="3"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="input" variability="continuous"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="z" valueReference="3" causality="output" variability="continuous" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="4" causality="output" variability="continuous" initial="exact"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="output" variability="discrete" initial="exact"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="flag_out" valueReference="0" causality="output" variability="discrete" initial="exact"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="1" causality="output" variability="discrete" initial="exact"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="ni" valueReference="2" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="bi" valueReference="1" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="ei" valueReference="3" causality="input" variability="discrete"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="eo" valueReference="4" causality="input" variability="discrete"><Enumeration declaredType="Other" start="1"/></ScalarVariable>
    <ScalarVariable name="speed" valueReference="5" causality="input" variability="continuous"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="mm" valueReference="6" causality="input" variability="continuous"><Real unit="mm" start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="7" causality="parameter" variability="fixed"><Real unit="m" start="1" min="0" max="10"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="5" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="count" valueReference="6" causality="parameter" variability="fixed"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="2" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="x"/></ScalarVariable>
    <ScalarVariable name="cp" valueReference="8" causality="calculatedParameter" variability="fixed"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="c" valueReference="9" causality="local" variability="constant"><Real start="3"/></ScalarVariable>
    <ScalarVariable name="km" valueReference="10" causality="parameter" variability="fixed"><Real unit="mm" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5"/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="20"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

/// Box's model description, parsed once.
pub fn box_md() -> &'static ModelDescription {
    static MD: std::sync::OnceLock<ModelDescription> = std::sync::OnceLock::new();
    MD.get_or_init(|| ModelDescription::parse(BOX).expect("Box is a valid model description"))
}

/// Every variable of Box as a connector of the matching kind.
pub const BOX_CONNECTORS: &[(&str, &str)] = &[
    ("u", "input"),
    ("v", "input"),
    ("y", "output"),
    ("z", "output"),
    ("w", "output"),
    ("n", "output"),
    ("flag_out", "output"),
    ("e", "output"),
    ("ni", "input"),
    ("bi", "input"),
    ("ei", "input"),
    ("eo", "input"),
    ("speed", "input"),
    ("mm", "input"),
    ("k", "parameter"),
    ("cp", "calculatedParameter"),
];

/// A Box component with all connectors and `extra` content.
pub fn box_component(name: &str, extra: &str) -> String {
    component(name, "box.fmu", BOX_CONNECTORS, extra)
}

"""Every XML file the project ships or generates is well-formed XML 1.0 by an independent,
strict parser (expat, through Python's xml.parsers.expat), and cosim refuses what expat
refuses (issue 18: examples/driven_arm.ssd had '--' inside a comment, which FMPy and the FMU
Manipulation Toolbox refuse and quick-xml accepts).

- shipped: every .xml/.ssd/.ssv file tracked by git;
- generated: modelDescription.xml of TwoLinkArm.fmu and IlcController.fmu, and of a
  controller exported by `cosim ilc --export-controller` (its start values are rewritten);
- refused: `cosim run` of an .ssd and `cosim validate` of an FMU whose XML breaks a
  well-formedness rule expat enforces, naming the line and column expat names.
"""

import pathlib
import subprocess
import zipfile
from xml.parsers import expat

import pytest

from artifacts import artifact

REPO = pathlib.Path(__file__).resolve().parents[2]
SUFFIXES = (".xml", ".ssd", ".ssv")


def expat_error(data):
    """None if expat parses `data` (bytes), else (line, column 1-based, message)."""
    parser = expat.ParserCreate()
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        return e.lineno, e.offset + 1, expat.errors.messages[e.code]
    return None


def shipped_files():
    listed = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                            check=True).stdout.split()
    return [REPO / name for name in listed if name.endswith(SUFFIXES)]


def test_the_project_ships_xml_files():
    names = {p.name for p in shipped_files()}
    assert {"driven_arm.ssd", "ilc_system.ssd", "SystemStructure.ssd", "arm_b.ssv"} <= names


@pytest.mark.parametrize("path", shipped_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_shipped_xml_is_well_formed(path):
    assert expat_error(path.read_bytes()) is None


@pytest.mark.parametrize("name", ["ILCOSIM_FMU", "ILCOSIM_CONTROLLER_FMU"])
def test_generated_model_descriptions_are_well_formed(name):
    with zipfile.ZipFile(artifact(name)) as archive:
        assert expat_error(archive.read("modelDescription.xml")) is None


def test_an_exported_controller_is_well_formed(tmp_path):
    exported = tmp_path / "Exported.fmu"
    run = subprocess.run(
        [str(artifact("ILCOSIM_COSIM")), "ilc", "--fmu", str(artifact("ILCOSIM_FMU")),
         "--trials", "1", "--out", str(tmp_path / "res"), "--export-controller", str(exported),
         "--controller-template", str(artifact("ILCOSIM_CONTROLLER_FMU"))],
        capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with zipfile.ZipFile(exported) as archive:
        assert expat_error(archive.read("modelDescription.xml")) is None


# (what breaks the rule, as a fragment inside the root element; expat's message)
MALFORMED = [
    ("<!-- run with --input -->", "not well-formed"),
    ("<!-- ends with a dash --->", "not well-formed"),
    ('<x a="1" a="2"/>', "duplicate attribute"),
    ('<x a="&nbsp;"/>', "undefined entity"),
    ("text ]]> here", "not well-formed"),
]


def malformed_ssd(fragment):
    """examples/driven_arm.ssd with `fragment` on a line of its own after the root's start
    tag (line 9 of the file)."""
    text = (REPO / "examples" / "driven_arm.ssd").read_text()
    marker = 'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">\n'
    assert marker in text
    return text.replace(marker, marker + fragment + "\n", 1)


@pytest.mark.parametrize("fragment,expat_message", MALFORMED)
def test_cosim_refuses_what_expat_refuses_with_its_line(fragment, expat_message, tmp_path):
    text = malformed_ssd(fragment)
    error = expat_error(text.encode())
    assert error is not None and expat_message in error[2], error
    line = text[: text.index(fragment)].count("\n") + 1
    assert error[0] == line
    ssd = tmp_path / "broken.ssd"
    ssd.write_text(text)
    run = subprocess.run([str(artifact("ILCOSIM_COSIM")), "run", str(ssd)],
                         capture_output=True, text=True)
    assert run.returncode == 1
    assert f"line {line}, column" in run.stderr, run.stderr
    assert "not well-formed XML" in run.stderr, run.stderr


def test_cosim_refuses_a_malformed_model_description(tmp_path):
    with zipfile.ZipFile(artifact("ILCOSIM_FMU")) as archive:
        entries = {info.filename: archive.read(info) for info in archive.infolist()}
    xml = entries["modelDescription.xml"].decode()
    head, rest = xml.split("\n", 1)
    entries["modelDescription.xml"] = (head + "\n<!-- a -- b -->\n" + rest).encode()
    assert expat_error(entries["modelDescription.xml"])[0] == 2
    broken = tmp_path / "Broken.fmu"
    with zipfile.ZipFile(broken, "w") as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
    for command in (["validate"], ["simulate"]):
        run = subprocess.run([str(artifact("ILCOSIM_COSIM")), *command, str(broken)],
                             capture_output=True, text=True)
        assert run.returncode == 1, run
        assert "line 2, column 1" in run.stderr and "'--' inside a comment" in run.stderr, \
            run.stderr

"""Modelica -> FMU pipeline, in two reproducible stages, and its checksum manifest.

  python tools/fmu.py sources   modelica/ -> rumoca fmi2 + fmi3 codegen -> fmus/src/{fmi2,fmi3}
                                (needs the rumoca compiler; see tools/rumoca_wheel.py)
  python tools/fmu.py build     fmus/src -> cmake + gcc (fmpy.build) -> fmus/CSTR.fmu,
                                fmus/CSTR_fmi3.fmu, and fmus/MANIFEST.json
  python tools/fmu.py verify    rebuild into a temporary folder and compare with the manifest;
                                check the Modelica hash (no compiler needed)
  python tools/fmu.py verify-sources   regenerate the sources with the compiler into a temporary
                                folder and require them byte-identical to fmus/src
  python tools/fmu.py verify-controller   load and flatten an exported Controller.mo (pyid export)
                                with the compiler: inputs, outputs and parameters as controller.json

rumoca draws a random GUID at every codegen; it lands in the guid/instantiationToken, the
modelIdentifier, the binary's name and C strings. ``sources`` replaces it everywhere by a UUID
derived from the generated content (with the GUID blanked), so unchanged Modelica gives
byte-identical sources. Zips have a fixed entry order, timestamps and permissions.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODELICA = ROOT / "modelica"
SRC = ROOT / "fmus" / "src"
FMUS = ROOT / "fmus"
MANIFEST = FMUS / "MANIFEST.json"
MODEL = "CSTRLab.Reactor"
PACKAGE = MODELICA / "CSTRLab" / "package.mo"
# every model the pipeline compiles: (Modelica class, rumoca target, sources below fmus/src, FMU)
MODELS = [(MODEL, "fmi2", "fmi2", "CSTR.fmu"), (MODEL, "fmi3", "fmi3", "CSTR_fmi3.fmu"),
          ("CSTRLab.ReactorSteadyInit", "fmi2", "steady_init/fmi2", "ReactorSteadyInit.fmu"),
          ("CSTRLab.ReactorSteadyInit", "fmi3", "steady_init/fmi3", "ReactorSteadyInit_fmi3.fmu")]
VENDOR_SRC = FMUS / "vendor" / "src"
# third-party stand-ins (not from the Modelica pipeline): folder -> FMU, with shared headers
VENDOR = {"reactor_vendor": ("vendor/ReactorVendor.fmu", ["cs_skeleton.h"]),
          "heated_tank": ("vendor/HeatedTank.fmu", ["cs_skeleton.h", "tank_model.h"]),
          "faulty_tank": ("vendor/FaultyTank.fmu", ["cs_skeleton.h", "tank_model.h"]),
          "reactor_init": ("vendor/ReactorInit.fmu", ["cs_skeleton.h"]),
          "state_space": ("vendor/StateSpace.fmu", ["fmi3_stubs.h"])}
VENDOR_PROVENANCE = ("hand-written C (fmus/vendor/src), compiled with fmpy.build.build_platform_binary "
                     "(cmake + gcc); not produced by the Modelica pipeline")
RUMOCA_FEATURES = "rumoca/fmi"
ZIP_TIME = (1980, 1, 1, 0, 0, 0)
GUID_RE = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def tree_hash(folder: Path) -> str:
    """sha256 over (relative path, content) of every file below folder, in sorted order."""
    h = hashlib.sha256()
    for p in sorted(q for q in folder.rglob("*") if q.is_file()):
        h.update(p.relative_to(folder).as_posix().encode() + b"\0")
        h.update(sha256_bytes(p.read_bytes()).encode() + b"\n")
    return h.hexdigest()


# -- stage 1: sources ------------------------------------------------------------------------
def _codegen(target: str, out: Path, model_name: str = MODEL) -> None:
    import rumoca
    session = rumoca.Session(roots=[str(MODELICA)])
    model = session.load(str(PACKAGE), model=model_name)
    result = model.codegen(target)
    result.save_all(str(out))


def normalise(folder: Path) -> str:
    """Replace rumoca's random GUID by a content-derived one; returns the new GUID."""
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    md = (folder / "modelDescription.xml").read_text()
    m = re.search(r'(?:guid|instantiationToken)="\{?(' + GUID_RE.pattern + r')\}?"', md)
    if not m:
        raise SystemExit(f"fmu: no GUID found in {folder / 'modelDescription.xml'}")
    old = m.group(1)
    forms = [old, old.replace("-", "_")]
    h = hashlib.sha256()
    for p in files:
        text = p.read_bytes()
        for f in forms:
            text = text.replace(f.encode(), b"GUID")
        h.update(p.relative_to(folder).as_posix().encode() + b"\0" + text)
    new = str(uuid.UUID(h.hexdigest()[:32], version=5))
    for p in files:
        data = p.read_bytes()
        data = data.replace(forms[0].encode(), new.encode()).replace(forms[1].encode(), new.replace("-", "_").encode())
        p.write_bytes(data)
        for f in forms:
            if f in p.name:
                p.rename(p.with_name(p.name.replace(f, new if f == forms[0] else new.replace("-", "_"))))
    return new


def generate_sources(dest: Path) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    for model, target, rel, _name in MODELS:
        out = dest / rel
        out.mkdir(parents=True)
        _codegen(target, out, model)
        normalise(out)


def cmd_sources(_args) -> None:
    generate_sources(SRC)
    print(f"fmu: sources written to {SRC.relative_to(ROOT)}")


def cmd_verify_sources(_args) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp) / "src"
        generate_sources(fresh)
        a, b = tree_hash(fresh), tree_hash(SRC)
        if a != b:
            diff = subprocess.run(["diff", "-rq", str(SRC), str(fresh)], capture_output=True, text=True).stdout
            raise SystemExit(f"fmu-verify: sources regenerated from modelica/ differ from fmus/src:\n{diff}"
                             "run `make fmu-sources fmu` and commit the result")
    print("fmu-verify: regenerated sources are byte-identical to fmus/src")


# -- stage 2: binaries and zip ---------------------------------------------------------------
def _zip(folder: Path, out: Path) -> None:
    entries = sorted(p for p in folder.rglob("*") if p.is_file())
    with zipfile.ZipFile(out, "w") as z:
        for p in entries:
            info = zipfile.ZipInfo(p.relative_to(folder).as_posix(), date_time=ZIP_TIME)
            info.external_attr = (0o755 if p.suffix == ".so" else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            z.writestr(info, p.read_bytes(), compresslevel=9)


def _use_pinned_cmake() -> None:
    """Put this interpreter's bin folder first on PATH: the pip-pinned cmake of
    requirements.txt, not whatever cmake the machine has, builds the binaries."""
    bindir = str(Path(sys.executable).parent)
    if not os.environ.get("PATH", "").startswith(bindir + os.pathsep):
        os.environ["PATH"] = bindir + os.pathsep + os.environ.get("PATH", "")


def _build_one(unzip_layout, out: Path) -> None:
    """Lay out an FMU folder with ``unzip_layout(folder)``, compile its binary, zip it to out."""
    from fmpy.build import build_platform_binary
    with tempfile.TemporaryDirectory() as tmp:
        unzip = Path(tmp) / "fmu"
        build = Path(tmp) / "build"
        build.mkdir()
        unzip_layout(unzip)
        # nothing of the temporary folders may reach the binary
        flags = f"-ffile-prefix-map={unzip}=. -ffile-prefix-map={build}=. -fno-ident"
        build_platform_binary(str(unzip.resolve()), str(build.resolve()),
                              cmake_options={"CMAKE_C_FLAGS": flags,
                                             "CMAKE_SHARED_LINKER_FLAGS": "-Wl,--build-id=sha1"})
        out.parent.mkdir(parents=True, exist_ok=True)
        _zip(unzip, out)


def _vendor_layout(folder: str, headers):
    def layout(unzip: Path) -> None:
        (unzip / "sources").mkdir(parents=True)
        shutil.copy2(VENDOR_SRC / folder / "modelDescription.xml", unzip / "modelDescription.xml")
        if (VENDOR_SRC / folder / "buildDescription.xml").exists():      # FMI 3 lists its sources there
            shutil.copy2(VENDOR_SRC / folder / "buildDescription.xml", unzip / "sources" / "buildDescription.xml")
        for f in ["model.c", *headers]:
            src = VENDOR_SRC / folder / f if (VENDOR_SRC / folder / f).exists() else VENDOR_SRC / f
            shutil.copy2(src, unzip / "sources" / f)
    return layout


def vendor_sources_hash(folder: str, headers) -> str:
    h = hashlib.sha256(tree_hash(VENDOR_SRC / folder).encode())
    for f in headers:
        h.update(f.encode() + b"\0" + sha256_bytes((VENDOR_SRC / f).read_bytes()).encode())
    return h.hexdigest()


def build_fmus(src_root: Path, out_dir: Path) -> dict:
    """Build every FMU of the project into out_dir; returns {relative name: sha256}."""
    _use_pinned_cmake()
    shas = {}
    for _model, _target, rel, name in MODELS:
        # the FMU folder layout is the one rumoca writes: modelDescription.xml and sources/
        _build_one(lambda unzip, r=rel: shutil.copytree(src_root / r, unzip), out_dir / name)
    for folder, (name, headers) in VENDOR.items():
        _build_one(_vendor_layout(folder, headers), out_dir / name)
    for name in [m[3] for m in MODELS] + [v[0] for v in VENDOR.values()]:
        shas[name] = sha256_bytes((out_dir / name).read_bytes())
    return shas


def tool_versions() -> dict:
    import fmpy
    _use_pinned_cmake()
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    cmake = subprocess.run(["cmake", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    return {"gcc": gcc, "cmake": cmake, "fmpy": fmpy.__version__}


def cmd_build(_args) -> None:
    shas = build_fmus(SRC, FMUS)
    old = json.loads(MANIFEST.read_text()) if MANIFEST.exists() else {}
    rumoca = old.get("rumoca", {})
    try:
        import rumoca as rm
        rumoca = {"version": rm.version(), "features": RUMOCA_FEATURES}
    except ImportError:
        pass  # building from committed sources: the compiler that made them stays recorded
    manifest = {
        "note": "sha256 of every committed FMU and of what it was built from; checked by make test",
        "modelica_sha256": tree_hash(MODELICA),
        "rumoca": rumoca,
        "tools": tool_versions(),
        "fmus": {name: {"sha256": shas[name], "fmi": target, "model": model,
                        "provenance": "rumoca codegen of modelica/",
                        "sources": f"fmus/src/{rel}", "sources_sha256": tree_hash(SRC / rel)}
                 for model, target, rel, name in MODELS},
    }
    for folder, (name, headers) in VENDOR.items():
        fmi = "fmi3" if 'fmiVersion="3.0"' in (VENDOR_SRC / folder / "modelDescription.xml").read_text() else "fmi2"
        manifest["fmus"][name] = {"sha256": shas[name], "fmi": fmi, "provenance": VENDOR_PROVENANCE,
                                  "vendor_sources": folder,
                                  "sources_sha256": vendor_sources_hash(folder, headers)}
    MANIFEST.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    for name, sha in shas.items():
        print(f"fmu: {name} {sha}")


def verify() -> list[str]:
    """Problems found (empty when the committed FMUs match their manifest and sources)."""
    problems = []
    if not MANIFEST.exists():
        return [f"{MANIFEST.relative_to(ROOT)} is missing: run `make fmu`"]
    man = json.loads(MANIFEST.read_text())
    if man.get("modelica_sha256") != tree_hash(MODELICA):
        problems.append("modelica/ changed since the FMU sources were generated (manifest "
                        "modelica_sha256 differs): run `make fmu-sources fmu` and commit the result")
    for name, entry in sorted(man.get("fmus", {}).items()):
        path = FMUS / name
        if not path.exists():
            problems.append(f"fmus/{name} is listed in the manifest but missing")
            continue
        sha = sha256_bytes(path.read_bytes())
        if sha != entry["sha256"]:
            problems.append(f"fmus/{name}: sha256 {sha} differs from the manifest's {entry['sha256']}")
        src = entry.get("sources")
        if src and tree_hash(ROOT / src) != entry["sources_sha256"]:
            problems.append(f"{src}: sources changed since fmus/{name} was built: run `make fmu`")
        vsrc = entry.get("vendor_sources")
        if vsrc and vendor_sources_hash(vsrc, VENDOR[vsrc][1]) != entry["sources_sha256"]:
            problems.append(f"fmus/vendor/src/{vsrc}: sources changed since fmus/{name} was built: "
                            "run `make fmu`")
    listed = set(man.get("fmus", {}))
    for p in sorted(FMUS.rglob("*.fmu")):
        rel = p.relative_to(FMUS).as_posix()
        if rel not in listed:
            problems.append(f"fmus/{rel} is not in {MANIFEST.relative_to(ROOT)}: every committed FMU "
                            "must be (run `make fmu`)")
    return problems


def rebuild_matches() -> list[str]:
    """Rebuild the generated FMUs from fmus/src in a temporary folder and compare sha256."""
    man = json.loads(MANIFEST.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        shas = build_fmus(SRC, Path(tmp))
    return [f"rebuilt {name} from fmus/src has sha256 {sha}, manifest says "
            f"{man['fmus'][name]['sha256']} (toolchain: {json.dumps(tool_versions())})"
            for name, sha in shas.items() if man["fmus"].get(name, {}).get("sha256") != sha]


def cmd_verify(_args) -> None:
    problems = verify() + rebuild_matches()
    if problems:
        raise SystemExit("fmu verify failed:\n  " + "\n  ".join(problems))
    print("fmu verify: FMUs, sources and Modelica match fmus/MANIFEST.json")


# -- the exported controller's Modelica (pyid export; needs the compiler) ------------------------
CONTROLLER_SCENARIO = ROOT / "scenarios" / "short.yaml"


def check_controller_modelica(mo: Path, exported: dict) -> list[str]:
    """Load and flatten an exported Controller.mo with rumoca; problems with its inputs, outputs
    and parameters against controller.json (``exported``): names, and the parameter values."""
    import rumoca
    try:
        # no library roots: the exported model must stand alone
        model = rumoca.Session(roots=[]).load(str(mo), model="Controller")
        flat = model.to_dict("flat")
    except Exception as exc:
        return [f"{mo}: rumoca {rumoca.version()} cannot load and flatten it: {exc}"]
    iface = exported["interface"]
    problems = []
    for role, view, want in (("inputs", model.inputs, iface["inputs"]),
                             ("outputs", model.outputs, iface["outputs"]),
                             ("parameters", model.parameters, iface["modelica_parameters"])):
        got = sorted({n.split("[")[0] for n in view.names})
        if got != sorted(want):
            problems.append(f"{mo}: flattened {role} {got}, controller.json names {sorted(want)}")
    values = {"Ts": exported["Ts"], "u_min": exported["limits"]["u_min"], "u_max": exported["limits"]["u_max"],
              "u_op": exported["operating_point"]["u_op"], "y_op": exported["operating_point"]["y_op"]}
    for name, want in values.items():
        if name in model.parameters.names:
            got = model.parameters[name].value
            if got is None or got != want:
                problems.append(f"{mo}: parameter {name} = {got} after flattening, controller.json says {want}")
    arrays = {"N": exported["discrete"]["num"], "P": exported["discrete"]["den"], "A": exported["anti_windup"]["A"]}
    for name, want in arrays.items():
        try:
            got = [_flat_number(e) for e in flat["variables"][name]["start"]["Array"]["elements"]]
        except (KeyError, TypeError, ValueError) as exc:
            problems.append(f"{mo}: cannot read the flattened binding of {name}: {exc!r}")
            continue
        if got != want:
            problems.append(f"{mo}: parameter {name} = {got} after flattening, controller.json says {want}")
    units = {"r": exported["units"]["r"], "y": exported["units"]["y"], "u": exported["units"]["u"]}
    for view in (model.inputs, model.outputs):
        for v in view:
            if (v.unit or "") != units.get(v.name, ""):
                problems.append(f"{mo}: {v.name} has unit {v.unit!r}, controller.json says {units.get(v.name)!r}")
    return problems


def controller_step_problems(mo: Path, exported: dict, steps: int = 30) -> list[str]:
    """Simulate the exported Modelica with rumoca on a unit step of r - y (inputs bound to
    constants, limits opened) and compare u just after each sample with u_op + the step
    response of controller.json's N(z)/P(z): the when/sample timing and the difference equation
    of Controller.mo are those of the FMUs and of pyid."""
    import re
    import numpy as np
    import rumoca
    import scipy.signal
    y_op, u_op, Ts = exported["operating_point"]["y_op"], exported["operating_point"]["u_op"], exported["Ts"]
    text = mo.read_text()

    def bind(m):
        name, attrs, desc = m.group(1), m.group(2), m.group(3)
        attrs = ", ".join(a for a in (x.strip() for x in attrs.split(",")) if a and not a.startswith("start="))
        value = y_op + 1.0 if name == "r" else y_op
        return f'  Real {name}{f"({attrs})" if attrs else ""} = {value!r} "{desc}";'
    bound, n = re.subn(r'^  input Real (r|y)\((.*)\) "(.*)";$', bind, text, flags=re.M)
    if n != 2:
        return [f"{mo}: could not bind the inputs r and y for the step test ({n} of 2 found)"]
    try:
        res = rumoca.Session(roots=[]).loads(bound, model="Controller", filename=mo.name).simulate(
            (0.0, steps * Ts), dt=Ts, params={"u_min": u_op - 1e6, "u_max": u_op + 1e6})
        t, u = np.asarray(res["time"]), np.asarray(res["u"])
    except Exception as exc:
        return [f"{mo}: rumoca cannot simulate the step test: {exc}"]
    after = [u[np.nonzero(np.abs(t - k * Ts) <= 1e-9 * Ts)[0][-1]] for k in range(steps)
             if np.any(np.abs(t - k * Ts) <= 1e-9 * Ts)]
    want = u_op + scipy.signal.lfilter(exported["discrete"]["num"], exported["discrete"]["den"], np.ones(steps))
    if len(after) != steps:
        return [f"{mo}: the simulation has samples at {len(after)} of the {steps} instants k*Ts"]
    err = float(np.max(np.abs(np.array(after) - want)))
    if not err <= 1e-12:
        return [f"{mo}: step response of the Modelica model differs from N(z)/P(z) by {err:.3g}"]
    return []


def _flat_number(expr) -> float:
    """A literal (possibly negated) real of rumoca's flat JSON."""
    if "Literal" in expr:
        return float(expr["Literal"]["value"]["Real"])
    if "Unary" in expr and expr["Unary"]["op"] == "Minus":
        return -_flat_number(expr["Unary"]["rhs"])
    raise ValueError(f"not a literal: {str(expr)[:80]}")


def cmd_verify_controller(_args) -> None:
    """Run the short scenario, write Controller.mo for its in-loop and its next controller, and
    require rumoca to load and flatten both with the interface of controller.json."""
    from pyid.experiment import run_experiment
    from pyid.export import modelica_for
    from pyid.scenario import load_scenario
    sc = load_scenario(CONTROLLER_SCENARIO)
    sc = sc.model_copy(update={"output": sc.output.model_copy(update={"figures": False, "export": False})})
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        run_experiment(sc, run, progress=False)
        for est in (1, None):
            text, exported = modelica_for(run, est)
            mo = Path(tmp) / f"est{exported['estimation']}" / "Controller.mo"
            mo.parent.mkdir()
            mo.write_text(text)
            problems += check_controller_modelica(mo, exported) + controller_step_problems(mo, exported)
    if problems:
        raise SystemExit("fmu-verify: exported Controller.mo:\n  " + "\n  ".join(problems))
    print("fmu-verify: exported Controller.mo (in-loop and next controller of scenarios/short.yaml) "
          "loads and flattens with rumoca, with the inputs, outputs and parameters of controller.json; "
          "its simulated step response is N(z)/P(z) within 1e-12")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, fn in (("sources", cmd_sources), ("build", cmd_build), ("verify", cmd_verify),
                     ("verify-sources", cmd_verify_sources), ("verify-controller", cmd_verify_controller)):
        sub.add_parser(name).set_defaults(fn=fn)
    args = ap.parse_args(argv)
    args.fn(args)


if __name__ == "__main__":
    main()

"""The FMU adapter's checks: each bad FMU or name fails with a message naming file and variable."""
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest

from pyid.plant import FMUPlant, PlantError, StepError

ROOT = Path(__file__).resolve().parents[1]
FMU2 = ROOT / "fmus" / "CSTR.fmu"


def rewrite(tmp_path, name, edit_md=None, drop=lambda n: False):
    out = tmp_path / name
    with zipfile.ZipFile(FMU2) as zin, zipfile.ZipFile(out, "w") as zout:
        for item in zin.infolist():
            if drop(item.filename):
                continue
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml" and edit_md:
                data = edit_md(data.decode()).encode()
            zout.writestr(item, data)
    return out


def test_missing_file(tmp_path):
    with pytest.raises(PlantError, match=r"nope\.fmu: FMU file not found"):
        FMUPlant(tmp_path / "nope.fmu", ["q_CH_cmd"], ["T"])


def test_not_a_zip(tmp_path):
    bad = tmp_path / "corrupt.fmu"
    bad.write_bytes(b"PK\x03\x04 this is not really a zip")
    with pytest.raises(PlantError, match="corrupt.fmu: not an FMU"):
        FMUPlant(bad, ["q_CH_cmd"], ["T"])


def test_model_exchange_only(tmp_path):
    me = rewrite(tmp_path, "me_only.fmu",
                 lambda md: re.sub(r"<CoSimulation.*?</CoSimulation>", "", md, flags=re.S))
    with pytest.raises(PlantError, match="me_only.fmu: the FMU has no Co-Simulation interface.*Model Exchange"):
        FMUPlant(me, ["q_CH_cmd"], ["T"])


def test_no_binary_for_platform(tmp_path):
    nob = rewrite(tmp_path, "nobin.fmu", drop=lambda n: n.startswith("binaries/"))
    with pytest.raises(PlantError, match=r"nobin.fmu: no binary for this platform \(binaries/linux64/"):
        FMUPlant(nob, ["q_CH_cmd"], ["T"])


def test_unknown_variable_lists_close_matches():
    with pytest.raises(PlantError, match=r"output variable 'T_ch' not found in the FMU; close matches: T_CH"):
        FMUPlant(FMU2, ["q_CH_cmd"], ["T_ch"])
    with pytest.raises(PlantError, match=r"input variable 'q_cmd' not found.*q_CH_cmd"):
        FMUPlant(FMU2, ["q_cmd"], ["T"])


def test_wrong_causality():
    with pytest.raises(PlantError, match="input 'T' has causality 'output'"):
        FMUPlant(FMU2, ["T"], ["T_CH"])


def test_failing_step_reports_time():
    # E = 5000 kJ/mol overflows exp() in the kinetics: the FMU's solver returns Error
    with FMUPlant(FMU2, ["q_CH_cmd"], ["T"], start_values={"E": 5e6}) as p:
        with pytest.raises(StepError, match=r"doStep from t = 0 s by h = 100 s \(step 0\) returned (Error|Discard)") as ei:
            p.set_inputs([1.5e-6])
            p.do_step(100.0)
        assert ei.value.time == 0.0 and ei.value.step_index == 0


def test_reset_restarts_from_start_values():
    with FMUPlant(FMU2, ["q_CH_cmd"], ["T"], tolerance=1e-10) as p:
        first = []
        for _ in range(50):
            p.set_inputs([0.5e-6]); p.do_step(1.0); first.append(p.get_outputs()[0])
        p.reset()
        assert p.time == 0.0 and p.get_outputs()[0] == pytest.approx(303.15, abs=1e-12)
        again = []
        for _ in range(50):
            p.set_inputs([0.5e-6]); p.do_step(1.0); again.append(p.get_outputs()[0])
        assert again == first


def test_unit_scale_and_offset():
    """fmu = scale * user + offset: cm3/s in, deg C out."""
    from pyid.plant import Signal
    with FMUPlant(FMU2, [Signal("q_CH_cmd", 1e-6)], [Signal("T", 1.0, 273.15), Signal("q_CH", 1e-6)]) as p:
        T_c, q = p.get_outputs()
        assert T_c == pytest.approx(30.0, abs=1e-9) and q == pytest.approx(1.50294, abs=1e-4)
        p.set_inputs([3.0]); p.do_step(1.0)
        assert p.get_outputs()[1] == pytest.approx(2.33, abs=1e-12)


def test_unsupported_fmi_version(tmp_path):
    old = rewrite(tmp_path, "fmi1.fmu", lambda md: md.replace('fmiVersion="2.0"', 'fmiVersion="1.0"'))
    with pytest.raises(PlantError, match=r"fmi1.fmu: (FMI version 1.0 is not supported|cannot read)"):
        FMUPlant(old, ["q_CH_cmd"], ["T"])


def test_fixed_communication_step_is_enforced(tmp_path):
    fixed = rewrite(tmp_path, "fixedstep.fmu", lambda md: md.replace(
        'canHandleVariableCommunicationStepSize="true"', 'canHandleVariableCommunicationStepSize="false"'))
    with FMUPlant(fixed, ["q_CH_cmd"], ["T"]) as p:
        p.check_step(1.0)
        p.do_step(1.0)
        with pytest.raises(PlantError, match="cannot handle a variable communication step"):
            p.do_step(10.0)


def test_fmi3_fixed_internal_step(tmp_path):
    src = ROOT / "fmus" / "CSTR_fmi3.fmu"
    out = tmp_path / "fixed3.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(out, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = re.sub(r"<CoSimulation ", '<CoSimulation fixedInternalStepSize="0.3" ',
                              data.decode(), count=1).encode()
            zout.writestr(item, data)
    with FMUPlant(out, ["q_CH_cmd"], ["T"]) as p:
        with pytest.raises(PlantError, match=r"sampling_time 1 s is not a whole multiple of the FMU's "
                                             r"fixedInternalStepSize 0.3 s"):
            p.check_step(1.0)
        p.check_step(0.9)


def test_parameter_cannot_be_a_signal():
    with pytest.raises(PlantError, match="output 'alpha' has causality 'parameter'"):
        FMUPlant(FMU2, ["q_CH_cmd"], ["alpha"])


def _limited(tmp_path, name, attrs, declared=False):
    """CSTR.fmu whose input q_CH_cmd declares min/max (``attrs``), on the variable or on a
    declared type."""
    def edit(md):
        if declared:
            md = md.replace("  <LogCategories>", f'  <TypeDefinitions>\n    <SimpleType name="Flow">\n'
                            f'      <Real {attrs}/>\n    </SimpleType>\n  </TypeDefinitions>\n  <LogCategories>', 1)
            return md.replace('<Real start="0.000001502939577764871"/>',
                              '<Real declaredType="Flow" start="0.000001502939577764871"/>', 1)
        return md.replace('<Real start="0.000001502939577764871"/>',
                          f'<Real {attrs} start="0.000001502939577764871"/>', 1)
    return rewrite(tmp_path, name, edit)


@pytest.mark.parametrize("declared", [False, True])
def test_an_input_range_beyond_the_fmus_declared_limits_is_refused(tmp_path, declared):
    """An FMU clamps (or refuses) inputs beyond the min/max it declares: a plant.input.range
    (user units) that maps beyond them would record inputs the plant never received (a probe's
    FMU clamped at 100 % while the range went to 160 %, and the identified model was wrong with
    no warning). One line naming the key, both ranges and the range to give; inside the limits,
    or at them, the check passes."""
    import yaml
    from pyid.experiment import prepare
    from pyid.plant import FMUArchive
    from pyid.scenario import load_scenario
    d = yaml.safe_load((ROOT / "scenarios" / "paper.yaml").read_text())
    for attrs, ok in (('min="0" max="2e-6"', False), ('max="2.33e-6"', True), ('min="1e-7"', False),
                      ('min="0" max="1e-5"', True)):
        fmu = _limited(tmp_path, f"lim{len(attrs)}{declared}.fmu", attrs, declared)
        d["plant"]["fmu"] = str(fmu)
        p = tmp_path / "lim.yaml"
        p.write_text(yaml.safe_dump(d))
        sc = load_scenario(p)
        archive = FMUArchive(sc.fmu_path)
        if ok:
            prepare(sc, archive)
            continue
        with pytest.raises(PlantError) as ei:
            prepare(sc, archive)
        msg = str(ei.value)
        assert "\n" not in msg and msg.startswith(f"{p}: plant.input.range: ")
        assert "input 'q_CH_cmd' is declared within [" in msg and "maps to [0, 2.33e-06]" in msg
        assert msg.endswith("give a range inside [0, 2]" if "max" in attrs else "give a range inside [0.1, inf]")


def test_a_start_value_on_a_calculated_output_is_refused():
    """plant.start_values on an output the FMU calculates was accepted and silently ignored (a
    probe's finding): one line naming the variable and why; a state with a start value stays
    settable."""
    from pyid.plant import FMUArchive, check_start_values
    with FMUArchive(ROOT / "fmus" / "vendor" / "HeatedTank.fmu") as a:
        with pytest.raises(PlantError, match=r"cannot set a start value of 'T_s': it is an output the FMU "
                                             r"calculates \(initial 'calculated'\)"):
            check_start_values(a.md, a.path, {"T_s": 300.0})
    with FMUArchive(ROOT / "fmus" / "vendor" / "StateSpace.fmu") as a:
        check_start_values(a.md, a.path, {"x0": [0.5, 0.0, 0.0]})


def test_a_wrong_or_unknown_signal_lists_what_the_fmu_offers(tmp_path):
    with pytest.raises(PlantError, match=r"input 'T' has causality 'output'.*; the FMU's Real inputs: q_CH_cmd$"):
        FMUPlant(FMU2, ["T"], ["T_CH"])
    # no close match: the inputs and outputs of the FMU instead
    with pytest.raises(PlantError, match=r"input variable 'zzz' not found in the FMU; the FMU's Real inputs: q_CH_cmd$"):
        FMUPlant(FMU2, ["zzz"], ["T"])
    with pytest.raises(PlantError, match=r"output variable 'zzz' not found in the FMU; the FMU's Real outputs: "
                                         r"T, T_CH, c_A, q_CH$"):
        FMUPlant(FMU2, ["q_CH_cmd"], ["zzz"])
    # an FMU without any input (a Van der Pol oscillator, a bouncing ball) says so
    closed = rewrite(tmp_path, "no_input.fmu", lambda md: md.replace(
        'name="q_CH_cmd" valueReference="34" causality="input" variability="continuous"',
        'name="q_CH_cmd" valueReference="34" causality="parameter" variability="tunable"'))
    with pytest.raises(PlantError, match=r"input 'q_CH_cmd' has causality 'parameter'.*; the FMU has no Real "
                                         r"input \(causality 'input'\)$"):
        FMUPlant(closed, ["q_CH_cmd"], ["T"])


def test_a_model_without_states_is_not_called_a_limit(monkeypatch):
    """A feedthrough y = D u (the Reference FMUs' Feedthrough) has no continuous states: its
    linearisation was reported as "an operating point on a limit of the input's range"."""
    import pyid.linearize as lin

    class NoStates:
        nx, u0 = 0, 0.0
        x0 = np.zeros(0)

        def __init__(self, archive, inp, out, sv):
            self.inp, self.out, self.path = inp, out, archive.path

        def eval(self, x, u):
            return np.zeros(0), u           # y = u

        def close(self):
            pass
    monkeypatch.setattr(lin, "ModelExchange", NoStates)
    with pytest.raises(PlantError, match=r"CSTR.fmu: the FMU's Model Exchange interface has no continuous "
                                         r"states.*give nominal.polynomials") as ei:
        lin.linearise(FMU2, "q_CH_cmd", "T", 0.5, u_range=(-2.0, 2.0))
    assert "limit" not in str(ei.value)


def test_a_start_value_outside_the_fmus_declared_min_max_is_refused(tmp_path):
    """FMI: a value outside a variable's min/max is an error, which many FMUs do not check (they
    compute with it). Checked before the FMU is loaded, element by element for an array, with
    the unsigned integers' own bound 0 (fmpy reads no min/max of FMI 3 UInt types)."""
    fmu = rewrite(tmp_path, "emin.fmu", lambda md: md.replace('<Real start="40000.0"/>',
                                                              '<Real start="40000.0" min="1000" max="1e6"/>', 1))
    for bad in (-5.0, 0.0, 2e6):
        with pytest.raises(PlantError, match=rf"emin.fmu: start value 'E' = {re.escape(f'{bad:g}')} is outside \[1000, 1e\+06\], "
                                             r"the range the FMU declares for it \(its min/max\)$"):
            FMUPlant(fmu, ["q_CH_cmd"], ["T"], start_values={"E": bad})
    for ok in (1000.0, 55000.0, 1e6):
        FMUPlant(fmu, ["q_CH_cmd"], ["T"], start_values={"E": ok}).close()
    space = ROOT / "fmus" / "vendor" / "StateSpace.fmu"
    with pytest.raises(PlantError, match=r"start value 'n' = -1 is outside \[0, inf\]"):
        FMUPlant(space, ["u[1]"], ["y[1]"], start_values={"n": -1})


def test_a_discrete_input_is_not_varied_through_model_exchange(tmp_path):
    """Model Exchange takes a discrete input only in event mode; the steady-state search set it in
    continuous-time mode and the Reference FMUs' Feedthrough refused ('can only be set ... in
    initialization mode or event mode'): no run was possible, even with operating_point.u. The
    search now simulates the Co-Simulation FMU; the linearisation says why it cannot."""
    from pyid.linearize import linearise
    from pyid.operating_point import _Search
    from pyid.plant import FMUArchive, Signal
    disc = rewrite(tmp_path, "disc.fmu", lambda md: md.replace(
        'name="q_CH_cmd" valueReference="34" causality="input" variability="continuous"',
        'name="q_CH_cmd" valueReference="34" causality="input" variability="discrete"'))
    inp = Signal("q_CH_cmd", scale=1e-6)
    for fmu, me in ((FMU2, True), (disc, False)):
        with FMUArchive(fmu) as a:
            assert _Search(a, inp, Signal("T"), (0.0, 2.33), 10.0, 1e-8, {}).has_me is me
    with pytest.raises(PlantError, match=r"disc.fmu: input 'q_CH_cmd' is discrete: the Model Exchange interface "
                                         r"takes it only in event mode.*give nominal.polynomials"):
        linearise(disc, inp, "T", 303.15)


def test_a_float32_signal_is_refused_as_such(tmp_path):
    src, out = ROOT / "fmus" / "CSTR_fmi3.fmu", tmp_path / "f32.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(out, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                md = data.decode()
                i = md.index('<Float64 name="q_CH_cmd"')
                j = md.index("</Float64>", i)
                data = (md[:i] + md[i:j].replace("<Float64", "<Float32", 1) + "</Float32>"
                        + md[j + len("</Float64>"):]).encode()
            zout.writestr(item, data)
    with pytest.raises(PlantError, match=r"f32.fmu: input 'q_CH_cmd' is a Float32; the adapter exchanges "
                                         r"Float64 \(FMI 3\) and Real \(FMI 2\) signals only"):
        FMUPlant(out, ["q_CH_cmd"], ["T"])

"""The screened redesign search (pyid.screening): the same choices as the exact path, bit for bit.

Every test here fails when the screen decides something the exact path would decide otherwise:
the grid's values are checked against the exact path's within their margins, and the rule's
choices with the screen against the choices without it, on random models and set-ups that
reach every branch (saturating candidates, profiles of steps, an overshoot bound of 0, rule
model_aware's keep / new-design paths, second-order models).
"""
import dataclasses

import numpy as np
import pytest

from pyid import redesign, screening
from pyid.controller import discretise
from pyid.design import DesignError, lq_design
from pyid.metrics import SetpointStep, performance_error
from pyid.model_loop import loop_is_stable, simulate_loop
from pyid.redesign import Outcome, choose_design, robustness
from pyid.yk import Model


def _fields(c):
    """Every field of a DesignChoice (or Controller), arrays by their bytes: bit for bit."""
    out = []
    for f in dataclasses.fields(c):
        v = getattr(c, f.name)
        if dataclasses.is_dataclass(v):
            out.append(_fields(v))
        elif isinstance(v, np.ndarray):
            out.append((v.dtype.str, v.shape, v.tobytes()))
        else:
            out.append(repr(v))
    return out


def _random_model(rng, order=None):
    n = int(order or rng.integers(1, 3))
    a = np.poly(-1.0 / 10 ** rng.uniform(1.3, 3.0, n)).real
    gain = rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-1, 1)
    b = np.array([gain * a[-1]])
    if n == 2 and rng.random() < 0.5:              # a zero, either half-plane
        b = np.array([gain * a[-1] * rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(0.5, 2.5), gain * a[-1]])
    return Model.of(a, b)


def _setup(rng, N=2000, wide=None):
    Ts = float(10 ** rng.uniform(-0.3, 0.5))
    t = np.arange(N) * Ts
    if rng.random() < 0.3:                          # a profile of two steps
        steps = [SetpointStep(50.0, 0.0, 3.0, t[N // 2]), SetpointStep(t[N // 2], 3.0, 1.0, t[-1] + Ts)]
        r = np.where(t >= 50.0, 3.0, 0.0) + np.where(t >= t[N // 2], -2.0, 0.0)
        step = dict(r0=0.0, r1=3.0, t_step=50.0, steps=steps)
    else:
        r = np.where(t >= 50.0, 3.0, 0.0)
        step = dict(r0=0.0, r1=3.0, t_step=50.0, steps=None)
    wide = rng.random() < 0.5 if wide is None else wide     # otherwise many candidates saturate
    limits = (-50.0, 50.0) if wide else (-float(rng.uniform(0.3, 3)), float(rng.uniform(0.3, 3)))
    return Ts, r, limits, step


@pytest.fixture
def exact_and_screened(monkeypatch):
    def both(fn):
        monkeypatch.setattr(redesign, "SCREEN", False)
        try:
            want = fn()
        except DesignError as exc:
            want = exc
        monkeypatch.setattr(redesign, "SCREEN", True)
        try:
            got = fn()
        except DesignError as exc:
            got = exc
        return want, got
    return both


def _same(want, got):
    if isinstance(want, Exception):
        assert isinstance(got, Exception) and str(got) == str(want)
    else:
        assert _fields(got) == _fields(want)


# -- the grid's values against the exact path ---------------------------------------------------
@pytest.mark.parametrize("seed", range(9))
def test_grid_values_agree_with_the_exact_path_within_a_fraction_of_their_margins(seed):
    """First order (the CSTR's): within 1 % of the margins; orders 2 and 3 (whose repeated
    observer roots leave many rows to the exact path): within 25 % (measured up to 11 %)."""
    rng = np.random.default_rng(seed)
    order = 1 if seed < 6 else 2 + seed % 2
    share = 1e-2 if order == 1 else 0.25
    M = _random_model(rng, order=order)
    Ts, r, limits, step = _setup(rng, wide=True)
    mu, phi = 1.0, float(10 ** rng.uniform(3, 7))
    obs = redesign._observer_grid(M.a, M.b, mu, phi, 10)
    g = screening.design_grid(M.a, M.b, mu, phi, obs, Ts, limits)
    assert g is not None and g.ok.any()
    L = screening.loop_grid(g, np.arange(obs.size), M.a, M.b, r, Ts)
    vals = screening.step_values(L, Ts, step["r0"], step["r1"], step["t_step"], step["steps"])
    V = Model.of(np.polymul(M.a, [1.0, 1 / 40.0]), M.b / 40.0)
    LV = screening.loop_grid(g, np.arange(obs.size), V.a, V.b, r, Ts)
    J, dJ = screening.performance_errors(LV, L, Ts, 1.0, 1e6)
    rob = screening.robustness_grid(M, V, g.p, g.q, Ts)
    checked = 0
    for j, o in enumerate(obs):
        ctrl = lq_design(M.a, M.b, mu, phi, -o)
        if not g.ok[j]:
            continue
        assert np.allclose(g.p[j], ctrl.p, rtol=1e-8, atol=0)
        assert rob[j] == pytest.approx(robustness(M, V, ctrl, Ts), rel=1e-8)
        dc = discretise(ctrl, Ts, *limits)
        if LV.sure[j]:
            assert (LV.rho[j] < 1) == loop_is_stable(V.a, V.b, dc, Ts)
        if not L.ok[j]:
            continue
        lm = simulate_loop(M.a, M.b, dc, r, Ts)
        assert np.max(np.abs(lm.y - L.y[j])) <= share * L.dy[j]
        assert np.max(np.abs(lm.u - L.u[j])) <= share * L.du[j]
        ov, st = redesign._metrics(lm, step["r0"], step["r1"], step["t_step"], step["steps"])
        assert abs(ov - vals[0][j]) <= share * vals[1][j] or ov == vals[0][j] == 0.0
        if vals[3][j]:
            assert st == vals[2][j]                     # a certain settling time is exact
        if LV.ok[j]:
            lv = simulate_loop(V.a, V.b, dc, r, Ts)
            assert abs(performance_error(lv.y, lm.y, lv.u, lm.u, Ts, 1.0, 1e6).J - J[j]) <= share * dJ[j]
        checked += 1
    assert checked >= (3 if order == 1 else 0)     # higher orders: often none (repeated roots)


def test_the_largest_gap_found_on_a_second_order_model_is_within_a_quarter_of_the_margin():
    """The case of the probe with the largest gap found (11 % of the margin): a slow,
    lightly damped second-order model with a zero, 8302 samples."""
    a = np.array([1.0, 0.13610252272896453, 0.0023130111107093052])
    b = np.array([-25.96911791670003, -1.3943708873153522])
    Ts, phi = 2.781330726260954, 2152992712354.6497
    r = np.where(np.arange(8302) >= 0, 1.0, 0.0)
    obs = redesign._observer_grid(a, b, 1.0, phi, 16)
    g = screening.design_grid(a, b, 1.0, phi, obs, Ts, (-1e12, 1e12))
    L = screening.loop_grid(g, np.arange(obs.size), a, b, r, Ts)
    rows = np.flatnonzero(g.ok & L.ok)
    assert rows.size >= 3
    worst = 0.0
    for j in rows:
        dc = discretise(lq_design(a, b, 1.0, phi, -obs[j]), Ts, -1e12, 1e12)
        lm = simulate_loop(a, b, dc, r, Ts)
        worst = max(worst, np.max(np.abs(lm.y - L.y[j])) / L.dy[j], np.max(np.abs(lm.u - L.u[j])) / L.du[j])
    assert worst <= 0.25


def test_a_repeated_observer_root_is_left_to_the_exact_path():
    """A second-order model's observer polynomial (s + o)^2 gives the loop a nearly repeated
    root: its eigenvectors are ill conditioned and the modal responses inaccurate, so the screen
    does not use them; those it uses agree with the exact path."""
    M = Model.of(np.polymul([200.0, 1.0], [50.0, 1.0]), [-2.0])
    r = np.where(np.arange(2000) >= 50, 3.0, 0.0)
    obs = redesign._observer_grid(M.a, M.b, 1.0, 1e4, 8)
    g = screening.design_grid(M.a, M.b, 1.0, 1e4, obs, 1.0, (-50, 50))
    L = screening.loop_grid(g, np.arange(obs.size), M.a, M.b, r, 1.0)
    assert g.ok.all() and not L.ok[:4].any()              # the slow observer roots
    for j in np.flatnonzero(L.ok):
        dc = discretise(lq_design(M.a, M.b, 1.0, 1e4, -obs[j]), 1.0, -50, 50)
        assert np.max(np.abs(simulate_loop(M.a, M.b, dc, r, 1.0).y - L.y[j])) <= 1e-2 * L.dy[j]


def test_a_saturating_candidate_is_left_to_the_exact_path():
    M = Model.of([1, 1 / 300], [-2 / 300])
    r = np.where(np.arange(2000) >= 50, 3.0, 0.0)
    obs = redesign._observer_grid(M.a, M.b, 1.0, 1e3, 8)
    g = screening.design_grid(M.a, M.b, 1.0, 1e3, obs, 1.0, (-0.2, 0.2))
    L = screening.loop_grid(g, np.arange(obs.size), M.a, M.b, r, 1.0)
    assert not L.ok.any()                      # every one hits the valve limit: none screened


@pytest.mark.parametrize("roots, b, phi, obs", [
    ([-1 / 100, -1 / 300, -1 / 600], [2 / 1.8e7], 1e6, [0.003, 0.01, 1e-5]),      # slow third order
    ([-1.0, -2.0, -3.0], [6.0], 1e-12, [1e-7, 1e-3, 0.3]),                        # observer far too slow
    ([-1 / 300], [-2 / 300], 1e6, [1e-6, 0.003, 30.0]),
])
def test_the_screen_passes_no_design_the_exact_path_refuses(roots, b, phi, obs):
    """Where lq_design refuses a design (Bezout gap, roots missed), the screen's design is not
    ok; where the screen's is ok, it is the exact path's to 1e-9."""
    M = Model.of(np.poly(roots).real, b)
    g = screening.design_grid(M.a, M.b, 1.0, phi, np.array(obs), 1.0, (-1, 1))
    for j, o in enumerate(obs):
        try:
            ctrl = lq_design(M.a, M.b, 1.0, phi, -o)
        except DesignError:
            assert g is None or not g.ok[j]
            continue
        if g is not None and g.ok[j]:
            assert np.allclose(g.p[j], ctrl.p, rtol=1e-9, atol=0)
            assert np.allclose(g.q[j][-ctrl.q.size:], ctrl.q, rtol=1e-9, atol=0)


# -- the rule's choices: the same with and without the screen -----------------------------------
@pytest.mark.parametrize("seed", range(10))
def test_zero_overshoot_choice_is_the_exact_paths_bit_for_bit(seed, exact_and_screened):
    rng = np.random.default_rng(100 + seed)
    M = _random_model(rng)
    Ts, r, limits, step = _setup(rng)
    kw = dict(mu=1.0, phi=float(10 ** rng.uniform(3, 7)), observer=-0.003, rule="zero_overshoot",
              redesign_index=int(rng.integers(1, 3)), factor=1.5,
              max_overshoot_pct=float(rng.choice([0.0, 0.5, 2.0])), Ts=Ts, limits=limits, r=r,
              grid=24, **step)
    _same(*exact_and_screened(lambda: choose_design(M.a, M.b, **kw)))


def _history(rng, M, kw):
    """Three records' outcomes: the a-priori design, a first redesign, a faster one."""
    c1 = lq_design(M.a, M.b, 1.0, kw["phi"] * 4, -0.5 / 10 ** rng.uniform(1.5, 2.5))
    c2 = lq_design(M.a, M.b, 1.0, kw["phi"], -1.0 / 10 ** rng.uniform(1.5, 2.5))
    c3 = lq_design(M.a, M.b, 1.0, kw["phi"] / 1.5, -1.0 / 10 ** rng.uniform(1.2, 2.0))
    st = float(rng.uniform(300, 1500))
    return [Outcome(c1, M, 3 * st, 5.0, 100.0),
            Outcome(c2, M, st, float(rng.choice([0.0, 0.3, 2.0])), float(rng.uniform(0.5, 5)),
                    float("nan")),
            Outcome(c3, M, st * float(rng.uniform(0.8, 1.2)), 0.0, float(rng.uniform(0.5, 5)),
                    st * 0.9)]


@pytest.mark.parametrize("seed", range(12))
def test_model_aware_choice_is_the_exact_paths_bit_for_bit(seed, exact_and_screened):
    rng = np.random.default_rng(200 + seed)
    M = _random_model(rng)
    Ts, r, limits, step = _setup(rng)
    extra = 10 ** rng.uniform(1.0, 2.3)                      # V: a lag that M misses, or M itself
    V = M if rng.random() < 0.2 else Model.of(np.polymul(M.a, [1.0, 1 / extra]), M.b / extra)
    kw = dict(mu=1.0, phi=float(10 ** rng.uniform(3, 6)), observer=-0.003, rule="model_aware",
              redesign_index=2, factor=1.5, max_overshoot_pct=float(rng.choice([0.0, 0.5])),
              Ts=Ts, limits=limits, r=r, grid=24, validation=V, common=(1.0, 1e6), **step)
    hist = _history(rng, M, kw)
    for k in (1, 2, 3):                       # first redesign; keep or new design; judge
        _same(*exact_and_screened(lambda: choose_design(M.a, M.b, history=hist[:k], **kw)))


def test_the_paper_set_up_uses_the_screen_and_it_gains(exact_and_screened, monkeypatch):
    """On the paper's set-up the screen decides nearly every grid point (it must, to be worth
    it) and the choice is the same."""
    M = Model.of([1.0, 0.00305884], [-0.01114664])
    V = Model.of([1.0, 9.52674732e-03, 2.35451022e-05], [-7.71995714e-03, -8.50526356e-05])
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    kw = dict(mu=1.0, phi=1e6, observer=-0.003, rule="model_aware", redesign_index=2, factor=1.5,
              max_overshoot_pct=0.5, Ts=1.0, limits=(-1.5029, 0.8270), r=r, r0=0.0, r1=3.0,
              t_step=100.0, validation=V, common=(1.0, 1e6))
    c1 = lq_design(M.a, M.b, 1.0, 1e6, -0.003)
    c2 = choose_design(M.a, M.b, history=[Outcome(c1, M, 1857.0, 12.0, 1021.0)], **kw)
    hist = [Outcome(c1, M, 1857.0, 12.0, 1021.0), Outcome.of(c2, M, 1167.0, 0.15, 7.18)]
    monkeypatch.setattr(screening, "STATS", {"screened": 0, "exact": 0, "fallbacks": 0})
    want, got = exact_and_screened(lambda: choose_design(M.a, M.b, history=hist, **kw))
    _same(want, got)
    exact_only = screening.STATS["exact"]
    monkeypatch.setattr(screening, "STATS", {"screened": 0, "exact": 0, "fallbacks": 0})
    choose_design(M.a, M.b, history=hist, **kw)
    assert screening.STATS["fallbacks"] == 0
    assert screening.STATS["screened"] >= 0.9 * exact_only
    assert screening.STATS["exact"] <= 0.1 * exact_only


def test_a_screen_that_misjudges_the_chosen_candidate_is_caught(monkeypatch, exact_and_screened):
    """A wrong screen (settling times 10 % off) picks a candidate whose exact prediction
    disagrees: the rule searches again on the exact path and returns its choice."""
    M = Model.of([1, 1 / 300], [-2 / 300])
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    kw = dict(mu=1.0, phi=1e6, observer=-0.003, rule="zero_overshoot", redesign_index=2, factor=1.5,
              max_overshoot_pct=0.5, Ts=1.0, limits=(-50.0, 50.0), r=r, r0=0.0, r1=3.0, t_step=100.0)
    real = screening.step_values

    def wrong(*a, **k):
        ov, dov, st, sure = real(*a, **k)
        return ov, dov, st * 1.1, sure
    monkeypatch.setattr(screening, "step_values", wrong)
    monkeypatch.setattr(screening, "STATS", {"screened": 0, "exact": 0, "fallbacks": 0})
    _same(*exact_and_screened(lambda: choose_design(M.a, M.b, **kw)))
    assert screening.STATS["fallbacks"] == 1


# -- inputs the screen cannot compute: the exact path decides (found by a probe) -------------
_FOURTH = dict(a=[1.0, 1.2515743525216048, 0.46089808734749543, 0.06150848433796269,
                  0.0022312840801904385],
               b=[0.0015116277800411605, 0.004134170801256943, -0.00044018917767541936,
                  9.344080391232063e-06])


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning", "ignore:overflow:RuntimeWarning")
@pytest.mark.parametrize("rule", ["zero_overshoot", "evidence", "model_aware"])
def test_designs_whose_discretisation_overflows_are_skipped_on_both_paths(rule, exact_and_screened):
    """A fourth-order model whose grid holds designs with fast unstable controller poles: their
    ZOH overflows, or grows by more than e^36 per sample (discretise's MAX_GROWTH). Such a design
    is no candidate on either path (the exact path used to crash on the first kind, and chose
    one of the second: a controller pole growing by e^142 per sample, with a predicted settling
    of one sample); both paths fail the same way, saying that no design was found (or, under
    model_aware, that the history's controller is such a design)."""
    a, b = np.array(_FOURTH["a"]), np.array(_FOURTH["b"])
    Ts, N = 5.625152145210887, 484
    r = np.where(np.arange(N) >= 10, 1.0, 0.0)
    M = Model.of(a, b)
    kw = dict(mu=1.0, phi=4.069705975028755e-06, observer=-1.0, rule=rule, redesign_index=2,
              factor=1.5, max_overshoot_pct=2.0, Ts=Ts, limits=(-1e6, 1e6), r=r, r0=0.0, r1=1.0,
              t_step=10 * Ts, grid=16)
    if rule == "model_aware":
        c1 = lq_design(a, b, 1.0, kw["phi"], -1.0)
        kw.update(validation=M, common=(1.0, 1.0),
                  history=[Outcome(c1, M, 300.0, 12.0, 100.0), Outcome(c1, M, 200.0, 0.0, 7.0, 190.0)])
    want, got = exact_and_screened(lambda: choose_design(a, b, **kw))
    # model_aware: the history's own controller (c1) is such a design, and says so
    why = "grow by e^" if rule == "model_aware" else "no design"
    assert isinstance(want, DesignError) and why in str(want), want
    _same(want, got)


def test_a_discretisation_that_overflows_is_a_design_error(monkeypatch):
    """A design with a controller pole at +1090 1/s, at Ts = 5.6 s: exp(6000) would overflow;
    discretise refuses it by its growth per sample, before the exponential. (This extreme
    design is at the edge of lq_design's own check of its roots, 1e-3 relative: 0.0015 off on
    an AMD EPYC, inside on an Intel Xeon; the check is set aside here, the test is
    discretise's.)"""
    from pyid import design
    monkeypatch.setattr(design, "check_factors", lambda *a, **k: None)
    C = lq_design(np.array(_FOURTH["a"]), np.array(_FOURTH["b"]), 1.0, 2.7131373166858364e-06,
                  -6.989612463117728)
    with pytest.raises(DesignError, match=r"controller poles with positive real part 1090\S*, 0.117\S* at "
                                          r"Ts = 5.62515 s grow by e\^6130 per sample"):
        discretise(C, 5.625152145210887)


def test_an_improper_validation_model_fails_the_same_way_on_both_paths(exact_and_screened):
    M = Model.of([1, 1 / 300], [-2 / 300])
    V = Model(np.array([1.0, 1 / 300]), np.array([-0.5, -2 / 300]))       # not strictly proper
    r = np.where(np.arange(1500) >= 50, 3.0, 0.0)
    c = lq_design(M.a, M.b, 1.0, 1e6, -0.003)
    kw = dict(mu=1.0, phi=1e6, observer=-0.003, rule="model_aware", redesign_index=2, factor=1.5,
              max_overshoot_pct=-1.0, Ts=1.0, limits=(-50.0, 50.0), r=r, r0=0.0, r1=3.0, t_step=50.0,
              validation=V, common=(1.0, 1e6),
              history=[Outcome(c, M, 1500.0, 5.0, 10.0), Outcome(c, M, 1400.0, 4.0, 9.0, 1300.0)])
    want, got = exact_and_screened(lambda: choose_design(M.a, M.b, **kw))
    # nothing passes and nothing was kept: the slower search, then the last record's controller,
    # whose check on the improper V refuses it (the same error on both paths)
    assert isinstance(want, DesignError) and "must be strictly proper" in str(want)
    _same(want, got)


def test_a_zero_overshoot_bound_is_screened(monkeypatch, exact_and_screened):
    """With max_overshoot_pct = 0 a candidate passes when it has no overshoot at all: a response
    below the set point by more than its margin has the exact path's overshoot, 0, exactly."""
    M = Model.of([1, 1 / 300], [-2 / 300])
    r = np.where(np.arange(3000) >= 100, 3.0, 0.0)
    kw = dict(mu=1.0, phi=1e6, observer=-0.003, rule="zero_overshoot", redesign_index=2, factor=1.5,
              max_overshoot_pct=0.0, Ts=1.0, limits=(-50.0, 50.0), r=r, r0=0.0, r1=3.0, t_step=100.0)
    monkeypatch.setattr(screening, "STATS", {"screened": 0, "exact": 0, "fallbacks": 0})
    want, got = exact_and_screened(lambda: choose_design(M.a, M.b, **kw))
    _same(want, got)
    n = screening.STATS["exact"]               # the exact search's points, then the screen's
    assert screening.STATS["fallbacks"] == 0 and screening.STATS["screened"] >= 0.8 * n


def test_a_zero_overshoot_rule_on_an_unstable_model_says_why_it_cannot_succeed():
    """With an open-loop pole in the right half-plane every stabilising loop's set-point step
    overshoots (E(p) = 0: the error changes sign); the rule's error said only that no design met
    the bound (a probe's doubt, on the Reference FMUs' StateSpace made unstable); the stable
    mirror image finds a design."""
    from pyid.errors import DesignError
    from pyid.redesign import choose_design
    a, b = np.array([1.0, -0.001]), np.array([0.01])
    N, Ts = 3000, 1.0
    r = np.where(np.arange(N) >= 100, 1.0, 0.0)
    with pytest.raises(DesignError) as ei:
        choose_design(a, b, mu=1.0, phi=1e6, observer=-0.003, rule="zero_overshoot", redesign_index=1,
                      factor=1.5, max_overshoot_pct=0.5, Ts=Ts, limits=(-1.0, 1.0), r=r, r0=0.0, r1=1.0,
                      t_step=100.0)
    msg = str(ei.value)
    assert "\n" not in msg and "open-loop pole in the closed right half-plane" in msg
    stable = np.array([1.0, 0.001])
    choose_design(stable, b, mu=1.0, phi=1e6, observer=-0.003, rule="zero_overshoot", redesign_index=1,
                  factor=1.5, max_overshoot_pct=0.5, Ts=Ts, limits=(-1.0, 1.0), r=r, r0=0.0, r1=1.0,
                  t_step=100.0)

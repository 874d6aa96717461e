"""Independent reference of the reactor, eqs. (1)-(3) of docs/method.md, integrated with scipy.

Written from docs/method.md, not from the Modelica source, so that FMU tests compare two
independent implementations of the same equations.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

P = dict(V=0.95e-3, A=0.065, V_CH=0.2e-3, rho=1000.0, c_p=4180.0, rho_CH=1000.0, c_pCH=4180.0,
         alpha=700.0, k_s=0.0, T_out=298.15, q_A=3.5e-6, q_B=0.5e-6, c_AV=8000 / 7, c_BV=8.0,
         z1=1.0, z2=1.0, k=1.19e-3, E=40e3, dH_neg=98e3, T_0=298.15, R=8.314462618,
         T_V=298.15, T_CHV=288.15, q_min=0.0, q_max=2.33e-6)


def rhs(t, x, q_cmd, p=P):
    c_A, T, T_CH = x
    q = p["q_A"] + p["q_B"]
    c_B = p["c_BV"] * p["q_B"] / q
    q_CH = min(max(q_cmd, p["q_min"]), p["q_max"])
    nu = p["k"] * c_A ** p["z1"] * c_B ** p["z2"] * math.exp(p["E"] * (T - p["T_0"]) / (p["R"] * T * p["T_0"]))
    g = p["A"] * p["alpha"] / (p["rho"] * p["c_p"] * p["V"])
    return [(p["q_A"] * p["c_AV"] - q * c_A) / p["V"] - 2 * nu,
            p["dH_neg"] * 2 * nu / (p["rho"] * p["c_p"]) + q / p["V"] * (p["T_V"] - T) - g * (T - T_CH)
            - p["k_s"] * g * (T - p["T_out"]),
            q_CH / p["V_CH"] * (p["T_CHV"] - T_CH)
            + p["A"] * p["alpha"] / (p["rho_CH"] * p["c_pCH"] * p["V_CH"]) * (T - T_CH)]


def steady_state(T, p=P):
    """(c_A, T_CH, q_CH) at reactor temperature T, by a numerical root search on rhs."""
    from scipy.optimize import fsolve

    def res(z):
        c_A, T_CH, q = z
        d = rhs(0, [c_A, T, T_CH], q * 1e-6, p)
        return [d[0], d[1], d[2]]
    return fsolve(res, [600.0, T - 2.0, 1.0], xtol=1e-12)


def simulate(x0, q_cmds, dt, p=P):
    """States after each interval of length dt with the commanded flow held (m^3/s)."""
    out = [np.array(x0, float)]
    x = np.array(x0, float)
    for q in q_cmds:
        sol = solve_ivp(rhs, (0.0, dt), x, args=(q, p), method="DOP853", rtol=1e-12, atol=1e-12)
        x = sol.y[:, -1]
        out.append(x.copy())
    return np.array(out)

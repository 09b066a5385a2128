#!/usr/bin/python3
"""The granmix model written the way a physicist would: Python, numpy, scipy.

The benchmark's peer (bench/run.sh).  Same equations as the
paper: the cooling rates of Santos, Kremer & Garzo for rough spheres, the
HCS as the root of xi_j - xi_1^tr = 0 in the log temperature ratios
(scipy.optimize.fsolve), the closed-form MSD (eq. R2theo) with numpy, and
for a given start the temperature ODEs with scipy.integrate.solve_ivp
(dense output) plus eq. R2 by scipy.integrate.quad at every time point.

    granmix_peer.py REQUEST.json OUT.json [--repeat R] [--rtol X]

reads a granmix /v1/msd request (species, restitution, start, times as a
list, tolerance) and writes a response-shaped JSON (species[].msd, T_tr,
T_rot, tau_v, D, msd_total, times) with a "peer" member holding the
timings: compute_s is the median of R runs of the computation alone, after
one warm-up run, measured inside this process with time.perf_counter (no
interpreter start-up, no imports, no JSON); import_s is what the imports
cost.  --rtol sets the ODE's relative tolerance (default: the request's).

    granmix_peer.py compare A.json B.json

prints (JSON) the largest relative differences of A against B.
"""
import json
import sys
import time

T_IMPORT = time.perf_counter()
import numpy as np  # noqa: E402
from scipy.integrate import quad, solve_ivp  # noqa: E402
from scipy.optimize import fsolve  # noqa: E402

T_IMPORT = time.perf_counter() - T_IMPORT


class Mixture:
    """Species arrays and the derived pair quantities (m_ki, q_ki, eta_ki, g2_ki)."""

    def __init__(self, req):
        sp = req["species"]
        self.n = len(sp)
        self.m = np.array([s["mass"] for s in sp], float)
        self.sigma = np.array([s["diameter"] for s in sp], float)
        self.dens = np.array([s["density"] for s in sp], float)
        self.q = np.array([s.get("inertia", 0.4) for s in sp], float)
        r = req.get("restitution", {})
        eps, beta = r.get("normal", 1.0), r.get("tangential", 1.0)
        mk, mi = self.m[:, None], self.m[None, :]
        qk, qi = self.q[:, None], self.q[None, :]
        self.m_red = mk * mi / (mk + mi)
        with np.errstate(invalid="ignore", divide="ignore"):
            q_red = qk * qi * (mk + mi) / (qk * mk + qi * mi)
        self.q_red = np.nan_to_num(q_red)
        self.alpha = self.m_red * (1 + eps)
        self.eta = self.m_red * self.q_red * (1 + beta) / (1 + self.q_red)
        sig_ki = 0.5 * (self.sigma[:, None] + self.sigma[None, :])
        phi = np.pi / 6 * np.sum(self.dens * self.sigma**3)
        if req.get("pair_correlation", "py") == "dilute":
            g2 = np.ones((self.n, self.n))
        else:
            s2 = np.sum(self.dens * self.sigma**2)
            g2 = 1 / (1 - phi) + (self.sigma[:, None] * self.sigma[None, :] * np.pi * s2
                                  / (4 * sig_ki * (1 - phi) ** 2))
        # nu_ki = nu_coef * sqrt(T_k/m_k + T_i/m_i)
        self.nu_coef = 4 * np.sqrt(2 * np.pi) / 3 * self.dens[None, :] * sig_ki**2 * g2
        self.rotates = (self.q > 0) & (beta > -1)

    def rates(self, Tt, Tr):
        """xi_k^tr, xi_k^rot and 1/tau_v,k at temperatures Tt, Tr (eqs. xitr, xirot, tauvconst)."""
        m, q = self.m, self.q
        V = Tt[:, None] / m[:, None] + Tt[None, :] / m[None, :]
        R = np.where(self.rotates, Tr / (m * np.where(q > 0, q, 1)), 0.0)
        W = R[:, None] + R[None, :]
        nu = self.nu_coef * np.sqrt(V)
        a, e = self.alpha, self.eta
        mk, Tk = m[:, None], Tt[:, None]
        loss = (a**2 + e**2) * V + e**2 * W
        xi_tr = np.sum(nu / (mk * Tk) * (2 * Tk * (a + e) - loss), axis=1)
        mq = (m * np.where(q > 0, q, 1))[:, None]
        Trk = np.where(self.rotates, Tr, 1.0)[:, None]
        xi_rot = np.sum(2 * nu * e / mq - nu * e**2 / (mq * Trk) * (V + W), axis=1)
        tau_inv = np.sum(0.5 * nu / (mk * Tk) * loss, axis=1)
        return xi_tr, xi_rot, tau_inv


def hcs(mix, T1=1.0, xtol=1e-13):
    """The HCS temperatures: fsolve on the log ratios of every T_tr but the
    first and every T_rot, with F = xi_j - xi_1^tr."""
    n, rot = mix.n, np.flatnonzero(mix.rotates)

    def temps(x):
        Tt = T1 * np.exp(np.concatenate(([0.0], x[: n - 1])))
        Tr = np.ones(n)
        Tr[rot] = T1 * np.exp(x[n - 1:])
        return Tt, Tr

    def F(x):
        Tt, Tr = temps(x)
        xt, xr, _ = mix.rates(Tt, Tr)
        return np.concatenate((xt[1:], xr[rot])) - xt[0]

    x, info, ier, msg = fsolve(F, np.zeros(n - 1 + len(rot)), xtol=xtol, full_output=True)
    if ier != 1:
        raise RuntimeError("fsolve: " + msg)
    Tt, Tr = temps(x)
    xt, _, tau_inv = mix.rates(Tt, Tr)
    Tr = np.where(mix.rotates, Tr, np.nan)
    return Tt, Tr, xt[0], 1 / tau_inv


PHASES = {}  # seconds of the last computation's parts, for the report


def msd_closed(mix, times, T1):
    """eq. R2theo for every species and the total, from the HCS."""
    t0 = time.perf_counter()
    Tt, Tr, xi, tau_v = hcs(mix, T1)
    PHASES["hcs_s"] = time.perf_counter() - t0
    D = Tt * tau_v / mix.m
    tau0 = 2 / xi
    t = np.asarray(times)[None, :]
    Dk, tv = D[:, None], tau_v[:, None]
    msd = 6 * Dk * tau0 * np.log1p(t / tau0) + 6 * Dk * tv * ((1 + t / tau0) ** (-tau0 / tv) - 1)
    PHASES["msd_s"] = time.perf_counter() - t0 - PHASES["hcs_s"]
    return {"T_tr": Tt, "T_rot": Tr, "tau_v": tau_v, "D": D, "msd": msd}


def msd_given(mix, times, Tt0, Tr0, rtol):
    """The temperature ODEs (eq. sys) and tau_k(t) (eq. dtau) with solve_ivp
    and dense output, then eq. R2 with quad at every time point."""
    n, rot = mix.n, mix.rotates
    Tr0 = np.where(rot, Tr0, 1.0)

    def f(t, y):
        Tt, Tr = y[:n], y[n:2 * n]
        xt, xr, _ = mix.rates(Tt, Tr)
        return np.concatenate((-xt * Tt, np.where(rot, -xr * Tr, 0.0), np.sqrt(Tt / Tt0)))

    t_end = max(times)
    t0 = time.perf_counter()
    sol = solve_ivp(f, (0, t_end), np.concatenate((Tt0, Tr0, np.zeros(n))), method="DOP853",
                    rtol=rtol, atol=1e-20, dense_output=True)
    if not sol.success:
        raise RuntimeError("solve_ivp: " + sol.message)
    PHASES["ode_s"] = time.perf_counter() - t0

    def state(t1):
        y = sol.sol(t1)
        Tt, Tr = y[:n], y[n:2 * n]
        _, _, tau_inv = mix.rates(Tt, Tr)
        tau_v = 1 / tau_inv
        D = Tt * tau_v / mix.m
        tauhat = tau_v * np.sqrt(Tt / Tt0)
        return y, D, tauhat

    msd = np.zeros((n, len(times)))
    Tser = np.zeros((n, len(times)))
    Rser = np.zeros((n, len(times)))
    for j, t in enumerate(times):
        y = sol.sol(t)
        Tser[:, j], Rser[:, j] = y[:n], y[n:2 * n]
        tau_t = y[2 * n:]
        for k in range(n):
            def integrand(t1):
                y1, D, tauhat = state(t1)
                return D[k] * -np.expm1(-(tau_t[k] - y1[2 * n + k]) / tauhat[k])

            val, _ = quad(integrand, 0, t, epsrel=0.25 * rtol, epsabs=0, limit=200)
            msd[k, j] = 6 * val
    PHASES["quad_s"] = time.perf_counter() - t0 - PHASES["ode_s"]
    _, _, tau_inv = mix.rates(Tt0, Tr0)
    return {"T_tr": Tt0, "T_rot": np.where(rot, Tr0, np.nan), "tau_v": 1 / tau_inv,
            "D": Tt0 / (tau_inv * mix.m), "msd": msd, "T_tr_series": Tser,
            "T_rot_series": np.where(rot[:, None], Rser, np.nan), "nfev": int(sol.nfev),
            "steps": len(sol.t) - 1}


def compute(req, rtol):
    mix = Mixture(req)
    times = req["times"]
    if req.get("start", "hcs") == "given":
        Tt0 = np.array([s["T_tr"] for s in req["species"]], float)
        Tr0 = np.array([s.get("T_rot", 1.0) for s in req["species"]], float)
        out = msd_given(mix, times, Tt0, Tr0, rtol)
    else:
        out = msd_closed(mix, times, req["species"][0].get("T_tr", 1.0))
    out["msd_total"] = mix.dens @ out["msd"] / mix.dens.sum()
    return out


def as_response(req, out):
    def num(x):
        return None if not np.isfinite(x) else float(x)

    species = []
    for k in range(len(req["species"])):
        sp = {"T_tr": num(out["T_tr"][k]), "T_rot": num(out["T_rot"][k]),
              "tau_v": num(out["tau_v"][k]), "D": num(out["D"][k]),
              "msd": [float(v) for v in out["msd"][k]]}
        if "T_tr_series" in out:
            sp["T_tr_series"] = [float(v) for v in out["T_tr_series"][k]]
        species.append(sp)
    return {"species": species, "times": list(req["times"]),
            "msd_total": [float(v) for v in out["msd_total"]]}


def run(argv):
    req_path, out_path = argv[0], argv[1]
    repeat, rtol = 3, None
    i = 2
    while i < len(argv):
        if argv[i] == "--repeat":
            repeat = int(argv[i + 1])
        elif argv[i] == "--rtol":
            rtol = float(argv[i + 1])
        i += 2
    with open(req_path) as f:
        req = json.load(f)
    if rtol is None:
        rtol = req.get("tolerance", 1e-10)
    t0 = time.perf_counter()
    out = compute(req, rtol)  # warm-up (and the result written)
    times = [time.perf_counter() - t0] if repeat == 0 else []
    for _ in range(repeat):
        t0 = time.perf_counter()
        compute(req, rtol)
        times.append(time.perf_counter() - t0)
    phases = dict(PHASES)
    times.sort()
    resp = as_response(req, out)
    resp["peer"] = {"compute_s": times[len(times) // 2], "min_s": times[0], "max_s": times[-1],
                    "repeats": repeat, "import_s": T_IMPORT, "rtol": rtol,
                    "ode_steps": out.get("steps"), "ode_nfev": out.get("nfev"),
                    "phases_last_run": phases}
    with open(out_path, "w") as f:
        json.dump(resp, f)
    print(json.dumps(resp["peer"]))


def compare(argv):
    """Largest relative difference of the MSD series, the time where it
    occurs, the largest over t >= 1 (past the short-time cancellation of the
    textbook closed form), and that of the t = 0 values T_tr, T_rot, tau_v,
    D; as JSON."""
    a, b = (json.load(open(p)) for p in argv[:2])
    times = b["times"]
    worst, at, late, start = 0.0, None, 0.0, 0.0
    for sa, sb in zip(a["species"], b["species"]):
        for j, (x, y) in enumerate(zip(sa["msd"], sb["msd"])):
            if x is not None and y is not None and y != 0:
                e = abs(x - y) / abs(y)
                if e > worst:
                    worst, at = e, times[j]
                if times[j] >= 1:
                    late = max(late, e)
        for key in ("T_tr", "T_rot", "tau_v", "D"):
            x, y = sa.get(key), sb.get(key)
            if x is not None and y is not None and y != 0:
                start = max(start, abs(x - y) / abs(y))
    print(json.dumps({"msd_max": worst, "msd_max_at": at, "msd_max_t_ge_1": late,
                      "t0_values_max": start}))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "compare":
        compare(sys.argv[2:])
    elif len(sys.argv) >= 3:
        run(sys.argv[1:])
    else:
        sys.stderr.write(__doc__)
        sys.exit(2)

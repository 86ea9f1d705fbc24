# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Walkthrough: model → trajectories → controllers → results
#
# This notebook is executed by the pipeline (`snakemake --cores 2`) with the run's
# configuration (`AFHSM_CONFIG`, default `config/config.yaml`) and reads the
# simulations it produced (`results/sim/*.npz`).  Every number printed here comes
# from the code; nothing is typed in by hand.

# %%
import json
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import afhsm
from afhsm.engine.simulate import Setup
from afhsm.physics.model import RobotParams, inertia_matrix, input_matrix
from afhsm.physics.trajectory import DesiredTrajectory

cfg = afhsm.default_config()  # honours AFHSM_CONFIG
results = Path(os.environ.get("AFHSM_RESULTS", "results"))
print("config:", afhsm.config.config_path())

# %% [markdown]
# ## 1. The robot model, Eqs (1)–(10)
# Nominal parameters (Table 2) and the plant the controllers do not know
# (d, m2, I2 perturbed by the configured uncertainty).

# %%
nominal = RobotParams.from_config(cfg["robot"])
setup = Setup.build("convex", "afhsm", cfg)
print("nominal:", nominal)
print("plant  :", setup.plant)
I = inertia_matrix(nominal, 0.3)
T = input_matrix(nominal, 0.3)
print("I(w) at theta=0.3 rad:\n", I.round(4))
print("eigenvalues of I:", np.linalg.eigvalsh(I).round(4), "(symmetric positive definite)")
print("T^T T =\n", (T.T @ T).round(6), "\n= diag(4, 4, 4 h^2): T has full column rank")

# %% [markdown]
# ## 2. Desired trajectories (Tables 3 and 5)
# Clamped cubic splines in time through the waypoints (rest to rest), heading along
# the path tangent; see the assumptions table in the report.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for ax, sc in zip(axes, cfg["scenarios"], strict=True):
    tr = DesiredTrajectory.from_config(cfg, sc)
    t = np.linspace(0, tr.duration, 2000)
    wd = tr(t)
    ax.plot(wd[:, 0], wd[:, 1], "k--", label="spline")
    ax.plot(*tr.waypoints.T, "o", ms=4, label="waypoints")
    ax.set(title=f"{sc}: {tr.length:.0f} m in {tr.duration:.0f} s", xlabel="x (m)", ylabel="y (m)", aspect="equal")
    ax.legend()
plt.show()

# %% [markdown]
# ## 3. Controllers and their switching gains
# Both controllers share Eq (44) and the saturation; the SM gain bounds |λ_o|, the
# AFHSM gain bounds |e_d| (Eq 55), both computed a priori along the desired
# trajectory over the corners of the uncertainty box.

# %%
for sc in cfg["scenarios"]:
    g = Setup.build(sc, "sm", cfg).gains
    print(f"{sc:9s} sup|lambda_o| = {np.round(g['lambda_o_sup'], 3)}  -> gamma_SM    = {np.round(g['sm'], 3)}")
    print(f"{'':9s} sup|e_d|      = {np.round(g['e_d_sup'], 3)}  -> gamma_AFHSM = {np.round(g['afhsm'], 3)}")

# %% [markdown]
# ## 4. Results of this run
# The metrics the pipeline wrote, and the Lyapunov function V of Eq (46) with the
# condition of Eq (55) checked along the AFHSM runs.

# %%
rows = []
for p in sorted((results / "sim").glob("*.json")):
    d = json.loads(p.read_text())
    m = d["metrics"]
    rows.append(
        (d["scenario"], d["controller"], m["rmse_x"], m["rmse_y"], m["rmse_theta"], m["tau_rms_x"], m["energy"])
    )
print(
    f"{'scenario':9s} {'ctrl':6s} {'rmse_x m':>10s} {'rmse_y m':>10s} {'rmse_th rad':>11s} {'tauX rms N':>11s} {'energy':>9s}"
)
for r in rows:
    print(f"{r[0]:9s} {r[1]:6s} {r[2]:10.3g} {r[3]:10.3g} {r[4]:11.3g} {r[5]:11.3g} {r[6]:9.3g}")

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for ax, sc in zip(axes, cfg["scenarios"], strict=True):
    for ctl in ("sm", "afhsm"):
        f = results / "sim" / f"{sc}_{ctl}.npz"
        if f.exists():
            d = np.load(f)
            ax.semilogy(d["t"], d["V"], label=ctl.upper())
    ax.set(title=f"V(t), Eq (46): {sc}", xlabel="t (s)", ylabel="V")
    ax.legend()
plt.show()
for sc in cfg["scenarios"]:
    f = results / "sim" / f"{sc}_afhsm.npz"
    if f.exists():
        d = np.load(f)
        gamma = np.array(json.loads(str(d["meta"]))["gamma"])
        held = np.mean(np.abs(d["e_d"]) < gamma, axis=0)
        print(f"{sc}: fraction of time gamma_i > |e_d,i| (Eq 55), axes x, y, theta:", held.round(3))

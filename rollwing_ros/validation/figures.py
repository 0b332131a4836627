"""Figures of the reproduction (PNG), drawn with matplotlib's Agg backend."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

LABELS = {
    "alpha": r"$\alpha$ = 1 rad",
    "eta_te": r"$\eta_{te}$ = 1 rad",
    "eta_le": r"$\eta_{le}$ = 1 rad",
}
STYLES = {"alpha": "-", "eta_te": "--", "eta_le": "-."}


def _save(fig: Any, out: Path, name: str) -> str:
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return name


def fig3(data: dict[str, Any], out: Path) -> str:
    """Fig. 3: 2-D lift after unit steps, with Wagner's function for the alpha step."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    tau = data["tau"]
    for k, cl in data["cl"].items():
        ax.plot(tau[1:], cl[1:], STYLES[k], label=LABELS[k])
    ax.plot(tau, data["wagner"], ":", color="k", label=r"2$\pi$ Wagner $\phi(2\tau)$ (Jones)")
    ax.set_xlim(0, tau[-1])
    ax.set_ylim(0, 7.5)
    ax.set_xlabel(r"$\tau = tU/c$")
    ax.set_ylabel(r"$C_L$")
    ax.set_title("Fig. 3: thin airfoil, lift after a step (km = 40, 160 wake elements)")
    ax.legend()
    ax.grid(alpha=0.3)
    return _save(fig, out, "fig3_airfoil_step_lift.png")


def fig4(data: dict[str, Any], out: Path) -> str:
    """Fig. 4: steady chordwise pressure of the airfoil."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, dp in data["dp"].items():
        ax.plot(data["x"], dp, STYLES[k], marker=".", label=LABELS[k])
    ax.set_ylim(-3, 15)
    ax.set_xlabel(r"$\bar x = x/c$")
    ax.set_ylabel(r"$\Delta p / \rho U^2$")
    ax.set_title(r"Fig. 4: thin airfoil, steady pressure ($\tau \to \infty$)")
    ax.legend()
    ax.grid(alpha=0.3)
    return _save(fig, out, "fig4_airfoil_pressure.png")


def fig5(data: dict[str, Any], out: Path) -> list[str]:
    """Fig. 5a/b: 3-D wing, total lift after unit steps and steady pressure near midspan."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    tau = data["tau"]
    for k, cl in data["cl"].items():
        ax.plot(tau[1:], cl[1:], STYLES[k], label=LABELS[k])
    ax.set_ylim(0, 2.2)
    ax.set_xlim(0, tau[-1])
    ax.set_xlabel(r"$\tau = tU/c$")
    ax.set_ylabel(r"$C_L$ (right wing)")
    ax.set_title("Fig. 5a: 3-D wing, total lift after a step")
    ax.legend()
    ax.grid(alpha=0.3)
    a = _save(fig, out, "fig5a_wing_step_lift.png")
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, dp in data["dp_mid"].items():
        ax.plot(data["x"], dp, STYLES[k], marker=".", label=LABELS[k])
    ax.set_ylim(-3, 6)
    ax.set_xlabel(r"$\bar x$")
    ax.set_ylabel(r"$\Delta p / \rho U^2$")
    ax.set_title(f"Fig. 5b: 3-D wing, steady pressure at span station y = {data['mid_y']:.2f}")
    ax.legend()
    ax.grid(alpha=0.3)
    return [a, _save(fig, out, "fig5b_wing_midspan_pressure.png")]


def fig6(data: dict[str, Any], out: Path) -> list[str]:
    """Fig. 6a/b: 3-D wing, local lift and moment (about c/4) along the span."""
    names = []
    for key, ylabel, fname, title in (
        ("cl_local", r"$C_{l,local}$", "fig6a_wing_local_lift.png", "Fig. 6a: local lift"),
        (
            "cm_local",
            r"$C_{m,local}$ about c/4",
            "fig6b_wing_local_moment.png",
            "Fig. 6b: local moment",
        ),
    ):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for k, v in data[key].items():
            ax.plot(data["y"], v, STYLES[k], marker="o", label=LABELS[k])
        ax.set_xlabel("y (fraction of span from the root)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend()
        ax.grid(alpha=0.3)
        names.append(_save(fig, out, fname))
    return names

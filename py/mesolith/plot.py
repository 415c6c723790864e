"""Figures in the paper's style (matplotlib, Agg backend: no display needed)."""
import csv

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def read_csv(path):
    """A CSV written by record.CSV as a dict of column name -> float array."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    data = np.array([[float(x) for x in r] for r in body if r], dtype=float).reshape(-1, len(head))
    return {h: data[:, k] for k, h in enumerate(head)}


def lattice(scene, path, title=None, ax=None, linewidth=0.6, particles=False):
    """The sample as in the paper's figures: black lines for intact links, grey for broken but
    contacting (sliding, locked), nothing for departed ones."""
    from matplotlib.collections import LineCollection
    plt = _plt()
    own = ax is None
    if own:
        pos = scene.bodies.pos
        w = np.ptp(pos[:, 0]) or 1.0
        h = np.ptp(pos[:, 1]) or 1.0
        fig, ax = plt.subplots(figsize=(4.0, 4.0 * h / w + 0.4))
    pos = scene.bodies.pos
    L = scene.interactions
    st = L.state
    seg = np.stack([pos[L.i], pos[L.j]], axis=1)
    intact = st == 0
    contact = (st == 1) | (st == 2)
    ax.add_collection(LineCollection(seg[contact], colors="0.6", linewidths=linewidth))
    ax.add_collection(LineCollection(seg[intact], colors="k", linewidths=linewidth))
    if particles:
        ax.scatter(pos[:, 0], pos[:, 1], s=1, c="k")
    ax.set_aspect("equal")
    ax.autoscale()
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=9)
    if own:
        fig.tight_layout()
        fig.savefig(path, dpi=150)
        plt.close(fig)
    return ax


def stress_strain(curves, path, xlabel="axial strain (compression positive)", ylabel="axial stress",
                  title=None):
    """Stress-strain curves: `curves` is a list of (label, strain array, stress array)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for label, e, s in curves:
        ax.plot(e, s, label=label, lw=1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    if len(curves) > 1 or curves[0][0]:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)

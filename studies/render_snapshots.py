#!/usr/bin/python3
"""3-D pictures of the canopy snapshots of a parabench run file (layout: docs/run-file.md).

    studies/render_snapshots.py RUN.h5 --times 0,1,2,5 --out shapes.png
        [--columns 4] [--mirror-y] [--payload-fixed] [--elev 20] [--azim -60] [--title TEXT]
        [--colour-by stress] [--canopy-only]

For each requested time the nearest stored snapshot is drawn: membranes as shaded polygons,
cables as lines, the payload (probe "payload", if any) as a dot. --mirror-y also draws the
mirror image about y = 0 (half models with symmetry); --payload-fixed draws every snapshot
relative to the payload position, as the paper's ring-slot sequences are. All panels share one
scale so that sizes compare. --colour-by stress colours each membrane element by its major
principal stress resultant σ1 (N/m, /xdmf/<snapshot>/stress_1; one colour scale for all
panels, clipped at the 95th percentile), slack elements (both principal stresses ≤ 0) grey and
wrinkled ones (σ2 ≤ 0 < σ1) with a darker edge; --canopy-only frames the membranes alone. Uses Debian's python3-numpy, python3-matplotlib and python3-h5py.
"""
import argparse
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit("render_snapshots.py: error: %s (apt-get install python3-numpy python3-h5py python3-matplotlib)" % e)


def fail(message):
    print("render_snapshots.py: error: " + message, file=sys.stderr)
    sys.exit(1)


class Run:
    """The mesh, the snapshots and the payload probe of a run file."""

    def __init__(self, path):
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            fail("cannot open %s: %s" % (path, e))
        with f:
            for name in ("/mesh/tri", "/mesh/quad", "/mesh/cable", "/snapshots/t", "/snapshots/x"):
                if name not in f:
                    fail("%s has no dataset %s" % (path, name))
            self.tri = np.asarray(f["/mesh/tri"][...], dtype=int)
            self.quad = np.asarray(f["/mesh/quad"][...], dtype=int)
            self.cable = np.asarray(f["/mesh/cable"][...], dtype=int)
            self.t = np.asarray(f["/snapshots/t"][...])
            self.x = np.asarray(f["/snapshots/x"][...])
            self.payload = int(f["/probes/payload"].attrs["node"]) if "/probes/payload" in f else None
            self.path = path
        if len(self.t) == 0:
            fail("%s holds no snapshots" % path)

    def membrane_fields(self, k):
        """(σ1, state) of the membrane elements at snapshot k, in the order of /mesh/tri then
        /mesh/quad (the sidecar's cell order, /xdmf/<k>)."""
        n = len(self.tri) + len(self.quad)
        with h5py.File(self.path, "r") as f:
            g = "/xdmf/%d" % k
            if g not in f or "stress_1" not in f[g]:
                fail("%s has no membrane stresses at snapshot %d (%s/stress_1)" % (self.path, k, g))
            return np.asarray(f[g]["stress_1"][:n]), np.asarray(f[g]["membrane_state"][:n])

    def nearest(self, time):
        return int(np.argmin(np.abs(self.t - time)))


SLACK_GREY = (0.78, 0.78, 0.78, 1.0)


def draw(ax, run, k, mirror_y, payload_fixed, extent, elev, azim, label, stress=None, canopy_only=False):
    """One snapshot; stress = (colormap, norm) colours the membranes by σ1; canopy_only leaves out
    the cables that do not lie on the canopy (lines, risers) and the payload."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    x = run.x[k].copy()
    if payload_fixed and run.payload is not None:
        x -= x[run.payload]
    copies = [x]
    if mirror_y:
        m = x.copy()
        m[:, 1] *= -1
        copies.append(m)
    light = np.array([0.3, -0.4, 0.85]) / np.linalg.norm([0.3, -0.4, 0.85])
    for c in copies:
        faces = [c[e] for e in run.tri] + [c[e] for e in run.quad]
        if faces:
            shade = []
            for p in faces:
                n = np.cross(p[1] - p[0], p[2] - p[0])
                norm = np.linalg.norm(n)
                shade.append(0.35 + 0.6 * abs(np.dot(n / norm, light)) if norm > 0 else 0.5)
            if stress is None:
                colors = [(0.85 * s, 0.45 * s + 0.1, 0.2 * s + 0.05, 1.0) for s in shade]
                edges = [(0, 0, 0, 0.15)] * len(faces)
            else:
                cmap, norm = stress
                sigma1, state = run.membrane_fields(k)
                colors, edges = [], []
                for s, v, st in zip(shade, sigma1, state):
                    base = SLACK_GREY if st == 2 else cmap(norm(v))
                    colors.append(tuple(min(1.0, (0.55 + 0.45 * s) * c) for c in base[:3]) + (1.0,))
                    edges.append((0, 0, 0, 0.55) if st == 1 else (0, 0, 0, 0.1))
            ax.add_collection3d(Poly3DCollection(faces, facecolors=colors, edgecolors=edges, linewidths=0.2))
        cables = run.cable
        if canopy_only and len(cables):
            on = np.zeros(len(c), bool)
            on[np.concatenate([run.tri.ravel(), run.quad.ravel()])] = True
            cables = cables[on[cables[:, 0]] & on[cables[:, 1]]]
        if len(cables):
            ax.add_collection3d(Line3DCollection([c[e] for e in cables], colors="0.2", linewidths=0.5))
        if run.payload is not None and not canopy_only:
            p = c[run.payload]
            ax.scatter([p[0]], [p[1]], [p[2]], color="k", s=12)
    centre, half = extent
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(label, fontsize=9)
    ax.tick_params(labelsize=6)


def render(path, times, out, columns=4, mirror_y=False, payload_fixed=False, elev=20.0, azim=-60.0, title=None,
           follow=True, colour_by=None, canopy_only=False):
    """Draws the snapshots nearest to `times` into `out` (PNG). With follow, each panel is
    centred on its own geometry (the system falls and flies); all panels share one size.
    colour_by "stress": membranes coloured by σ1 on one scale (0 to the 95th percentile of the
    drawn snapshots' σ1), slack grey, wrinkled with dark edges; a colour bar. canopy_only frames
    the membranes alone (the lines and the payload left out)."""
    if colour_by not in (None, "stress"):
        fail("--colour-by: expected 'stress', got '%s'" % colour_by)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Run(path)
    ks = [run.nearest(t) for t in times]
    boxes = []
    canopy = np.unique(np.concatenate([run.tri.ravel(), run.quad.ravel()]))
    if canopy_only and not len(canopy):
        fail("%s: --canopy-only needs membranes" % path)
    for k in ks:
        x = run.x[k] - (run.x[k][run.payload] if payload_fixed and run.payload is not None else 0)
        if canopy_only:
            x = x[canopy]
        if mirror_y:
            x = np.vstack([x, x * np.array([1, -1, 1])])
        boxes.append((x.min(axis=0), x.max(axis=0)))
    half = 0.5 * max(float(np.max(hi - lo)) for lo, hi in boxes) * 1.05
    if not follow:
        lo = np.min([b[0] for b in boxes], axis=0)
        hi = np.max([b[1] for b in boxes], axis=0)
        half = 0.5 * float(np.max(hi - lo)) * 1.05
    stress = None
    if colour_by == "stress":
        sig = np.concatenate([run.membrane_fields(k)[0] for k in ks])
        top = float(np.percentile(sig[sig > 0], 95)) if np.any(sig > 0) else 1.0
        stress = (plt.get_cmap("viridis"), matplotlib.colors.Normalize(vmin=0.0, vmax=top))
    rows = (len(ks) + columns - 1) // columns
    fig = plt.figure(figsize=(3.2 * min(columns, len(ks)) + (0.9 if stress else 0), 3.2 * rows))
    for i, k in enumerate(ks):
        ax = fig.add_subplot(rows, min(columns, len(ks)), i + 1, projection="3d")
        lo, hi = boxes[i]
        centre = 0.5 * (lo + hi) if follow else 0.5 * (np.min([b[0] for b in boxes], axis=0) +
                                                         np.max([b[1] for b in boxes], axis=0))
        draw(ax, run, k, mirror_y, payload_fixed, (centre, half), elev, azim, "t = %.3g s" % run.t[k], stress,
             canopy_only)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    if stress:
        fig.subplots_adjust(right=0.86)
        bar = fig.add_axes([0.89, 0.15, 0.02, 0.7])
        cb = fig.colorbar(matplotlib.cm.ScalarMappable(norm=stress[1], cmap=stress[0]), cax=bar)
        cb.set_label("σ1 (N/m)", fontsize=8)
        cb.ax.tick_params(labelsize=7)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return [float(run.t[k]) for k in ks]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--times", required=True, help="comma-separated times (s); the nearest snapshots are drawn")
    ap.add_argument("--out", required=True, help="PNG file")
    ap.add_argument("--columns", type=int, default=4)
    ap.add_argument("--mirror-y", action="store_true")
    ap.add_argument("--payload-fixed", action="store_true")
    ap.add_argument("--elev", type=float, default=20.0)
    ap.add_argument("--azim", type=float, default=-60.0)
    ap.add_argument("--title")
    ap.add_argument("--colour-by", choices=["stress"], help="colour the membranes by σ1 (N/m)")
    ap.add_argument("--canopy-only", action="store_true", help="frame the membranes alone (no lines, no payload)")
    a = ap.parse_args()
    try:
        times = [float(t) for t in a.times.split(",")]
    except ValueError:
        fail("--times: expected comma-separated numbers, got '%s'" % a.times)
    if a.columns < 1:
        fail("--columns: expected >= 1")
    drawn = render(a.run, times, a.out, a.columns, a.mirror_y, a.payload_fixed, a.elev, a.azim, a.title,
                   colour_by=a.colour_by, canopy_only=a.canopy_only)
    print("%s: snapshots at t = %s" % (a.out, ", ".join("%.4g" % t for t in drawn)))


if __name__ == "__main__":
    main()

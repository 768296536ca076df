"""Tables in Markdown, CSV and LaTeX (booktabs), each stamped with the commit, the machine, the
date and the command that made it."""
import csv
import datetime
import io
import math
import os
import platform
import subprocess

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # studies/


def fmt(x, digits=3):
    """A number for a table: '-' for None, 'NaN' for non-finite, else `digits` significant digits."""
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if not math.isfinite(x):
        return "NaN"
    return f"{x:.{digits}g}"


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def commit():
    try:
        rev = subprocess.run(["git", "-C", HERE, "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", HERE, "status", "--porcelain", "--untracked-files=no", "--", "."],
                               capture_output=True, text=True, check=True).stdout.strip()
        return rev + ("+local changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def stamp(command, loads=(), revisions=()):
    """The provenance of a result: commit (the revisions the runs were made with, else the
    checkout's), machine, date, command, and the machine's load (1-minute load average) over the
    runs it summarises."""
    loads = [x for x in loads if x is not None and math.isfinite(x)]
    return {"commit": ", ".join(revisions) if revisions else commit(), "machine": f"{cpu_model()}, {os.cpu_count()} cores",
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "command": command,
            "load": f"1-min load average {min(loads):.2f}-{max(loads):.2f} during the runs" if loads else "unknown"}


def stamp_text(s):
    return f"commit {s['commit']} · {s['machine']} · {s['date']} · {s['load']} · `{s['command']}`"


class Table:
    def __init__(self, title, columns, rows, notes=()):
        self.title, self.columns, self.rows, self.notes = title, list(columns), [list(r) for r in rows], list(notes)

    def markdown(self, st=None):
        out = [f"#### {self.title}", "", "| " + " | ".join(self.columns) + " |",
               "|" + "|".join("---" for _ in self.columns) + "|"]
        out += ["| " + " | ".join(fmt(c).replace("|", "/") for c in r) + " |" for r in self.rows]
        out.append("")
        out += [f"- {n}" for n in self.notes]
        if st:
            out += ["", f"<sub>{stamp_text(st)}</sub>"]
        return "\n".join(out) + "\n"

    def csv(self, st=None):
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        if st:
            for k in ("commit", "machine", "date", "load", "command"):
                buf.write(f"# {k}: {st[k]}\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow([fmt(c, 6) for c in r])
        return buf.getvalue()

    def latex(self, st=None):
        def esc(s):
            s = str(s)
            for a, b in (("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("$", r"\$"), ("#", r"\#"),
                         ("_", r"\_"), ("{", r"\{"), ("}", r"\}"), ("~", r"\textasciitilde{}"),
                         ("^", r"\textasciicircum{}")):
                s = s.replace(a, b)
            return s

        lines = []
        if st:
            lines += [f"% {k}: {st[k]}" for k in ("commit", "machine", "date", "load", "command")]
        lines += [r"\begin{table}", r"\centering", rf"\caption{{{esc(self.title)}}}",
                  r"\begin{tabular}{" + "l" * len(self.columns) + "}", r"\toprule",
                  " & ".join(esc(c) for c in self.columns) + r" \\", r"\midrule"]
        lines += [" & ".join(esc(fmt(c)) for c in r) + r" \\" for r in self.rows]
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
        return "\n".join(lines) + "\n"


def write_tables(directory, name, tables, st):
    """Writes NAME.md (every table), and per table NAME_<k>.csv and NAME_<k>.tex; returns the paths."""
    os.makedirs(directory, exist_ok=True)
    paths = []
    md = os.path.join(directory, f"{name}.md")
    with open(md, "w", encoding="utf-8") as f:
        f.write("\n".join(t.markdown() for t in tables))
        f.write(f"\n<sub>{stamp_text(st)}</sub>\n")
    paths.append(md)
    for k, t in enumerate(tables):
        slug = f"{name}_{k + 1}"
        for ext, body in (("csv", t.csv(st)), ("tex", t.latex(st))):
            p = os.path.join(directory, f"{slug}.{ext}")
            with open(p, "w", encoding="utf-8") as f:
                f.write(body)
            paths.append(p)
    return paths

#!/usr/bin/env python3
"""Prototype of the proposed render_manual_page() (../config_render_man.cpp).

It reads the rendered reference docs/configuration.md (which render_reference_markdown()
makes from config/parameters.cpp, so it carries every key's type, unit, default, range
and description) and writes the roff that the C++ function would write. It exists only
to produce the draft docs/stepguard.yaml.5 without building the project; once
`stepguard check-config --print-man` exists, that is the source of the page.

usage: render_manpage_prototype.py /work/main/docs/configuration.md > stepguard.yaml.5
"""
import re
import sys


def roff(text):
    out, in_code = [], False
    for c in text:
        if c == "\\":
            out.append("\\e")
        elif c == "-":
            out.append("\\-")
        elif c == "`":
            in_code = not in_code
            out.append("\\fB" if in_code else "\\fR")
        else:
            out.append(c)
    if in_code:
        out.append("\\fR")
    out = "".join(out)
    if out[:1] in (".", "'"):
        out = "\\&" + out
    return out


def bold(text):
    return "\\fB" + roff(text) + "\\fR"


def parse(markdown):
    rules, sections = [], []
    lines = markdown.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^- `([^`]+)` (greater than|at least) `([^`]+)`$", line)
        if m:
            rules.append(m.groups())
        m = re.match(r"^## (\S+)$", line)
        if m:
            name = m.group(1)
            description = lines[i + 2]
            keys = []
            i += 3
            while i < len(lines) and not lines[i].startswith("## "):
                row = lines[i]
                if row.startswith("| `"):
                    cells = [c.strip() for c in row.strip().strip("|").split(" | ")]
                    key, ptype, unit, default, prange, desc = cells
                    keys.append(dict(key=key.strip("`"), type=ptype, unit=unit,
                                     default=default.strip("`"), range=prange,
                                     description=desc))
                i += 1
            sections.append((name, description, keys))
            continue
        i += 1
    return rules, sections


def value_line(k):
    line = "Type: " + k["type"] + "; default: " + bold(k["default"])
    if k["type"] in ("real", "integer"):
        lo, hi = k["range"].split(" .. ")
        line += "; range " + roff(lo) + " .. " + roff(hi)
        if k["unit"]:
            line += " " + roff(k["unit"])
    elif k["type"] == "enum":
        line += "; " + roff(k["range"])
    return line + "."


HEAD = r""".\" Rendered by render_manual_page() (config/config_render.cpp) from the
.\" declarations in config/parameters.cpp; a unit test keeps this file equal to it.
.\" Regenerate with: stepguard check-config --print-man > docs/stepguard.yaml.5
.TH STEPGUARD.YAML 5 "" "stepguard 0.1.0" "File Formats"
.SH NAME
stepguard.yaml \- configuration of the stepguard drop\-off warning service
.SH SYNOPSIS
.I /etc/stepguard/stepguard.yaml
.SH DESCRIPTION
.BR stepguard (1)
reads one YAML file of sections, each a mapping of keys to values.
The shipped file lists every key with its default; a key left out keeps
its default, so a site file needs only the keys it changes.
Files given with repeated
.B \-c
options are layered, keys of later files winning, and
.BI \-\-set " section.key=value"
overrides a single key after them.
.PP
Every problem of a file is reported at once, each as
.IB FILE : LINE : COLUMN : " KEY" : " PROBLEM" ,
and a file with a problem is not used: the service does not start, or on
a reload (SIGHUP) keeps the configuration it runs with.
Check a file without starting anything with
.BR "stepguard check\-config" " \fIFILE\fP."
.PP
Numbers are plain YAML scalars: a real may be written as 38 or 38.0, an
integer takes no decimal point, and a quoted number is a string, refused
where a number is expected.
Booleans are
.B true
or
.B false
(not yes, no, on or off).
Paths and texts may be quoted; an enum is one of the names listed.
.SS Rules between keys
Beyond its own range, a key must relate to another as follows:
"""

TAIL = r""".SH FILES
.TP
.I /etc/stepguard/stepguard.yaml
The configuration
.B stepguard run
reads when no
.B \-c
is given: the service's.
The package ships it with every default and keeps local changes to it
as a conffile.
.SH EXAMPLES
A site file for two V4L2 cameras, the motors on lines 17, 18 and 27 of
the first GPIO chip, layered over the shipped file with
.BR "\-c \%/etc/stepguard/stepguard.yaml \-c site.yaml" :
.PP
.RS
.EX
source:
  type: v4l2
  calibration_file: /etc/stepguard/stereo.yaml
camera:
  left_device: /dev/v4l/by\-id/usb\-rig_left\-video\-index0
  right_device: /dev/v4l/by\-id/usb\-rig_right\-video\-index0
mount:
  camera_height_m: 0.85
  tilt_deg: 35.0
haptics:
  left_line: 17
  centre_line: 18
  right_line: 27
.EE
.RE
.SH SEE ALSO
.BR stepguard (1)
"""


def main():
    rules, sections = parse(open(sys.argv[1], encoding="utf-8").read())
    out = [HEAD]
    for key, relation, other in rules:
        out.append(".IP \\(bu 2\n" + bold(key) + " " + relation + " " + bold(other) + "\n")
    out.append(".SH KEYS\n")
    for name, description, keys in sections:
        out.append(".SS " + roff(name) + "\n" + roff(description) + "\n")
        for k in keys:
            out.append(".TP\n.B " + roff(k["key"]) + "\n" + roff(k["description"]) +
                       ".\n.br\n" + value_line(k) + "\n")
    out.append(TAIL)
    sys.stdout.write("".join(out))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Reads a DXF file with ezdxf, audits it and prints what it holds as one JSON object:
the DXF version, the audit's errors and fixes, the messages ezdxf logged while loading (a
repair it made silently shows here), entity counts by type and by layer, the colors (ACI and
true color) by entity type, and every SPLINE's definition. Exits 1 when the audit finds errors
or the load logged warnings, 2 when the file cannot be read. Used by tests/io/dxf_test.cpp.

Usage: python3 tests/io/dxf_audit.py FILE.dxf
"""
import collections
import json
import logging
import sys

import ezdxf


class Collect(logging.Handler):
    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def main(path):
    log = Collect()
    logging.getLogger("ezdxf").addHandler(log)
    try:
        doc = ezdxf.readfile(path)
    except (IOError, ezdxf.DXFStructureError) as error:
        print(json.dumps({"error": str(error)}))
        return 2
    auditor = doc.audit()
    msp = doc.modelspace()
    types = collections.Counter()
    layers = collections.Counter()
    colors = collections.Counter()
    splines = []
    for e in msp:
        kind = e.dxftype()
        types[kind] += 1
        layers[e.dxf.layer] += 1
        rgb = e.rgb
        colors["%s %d %s" % (kind, e.dxf.color, "-" if rgb is None else "%02x%02x%02x" % rgb)] += 1
        if kind == "SPLINE":
            splines.append({
                "degree": e.dxf.degree,
                "flags": e.dxf.flags,
                "knots": list(e.knots),
                "control_points": [list(p) for p in e.control_points],
                "weights": list(e.weights),
            })
    result = {
        "version": doc.dxfversion,
        "audit_errors": [str(x.message) for x in auditor.errors],
        "audit_fixes": [str(x.message) for x in auditor.fixes],
        "load_warnings": log.messages,
        "types": types,
        "layers": layers,
        "colors": colors,
        "splines": splines,
    }
    print(json.dumps(result))
    return 1 if auditor.has_errors or log.messages else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))

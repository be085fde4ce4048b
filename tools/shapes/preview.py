#!/usr/bin/env python3
"""Big preview of a few shapes: python3 tools/shapes/preview.py OUT.png name..."""
import json, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from generate import LIB, contact_sheet  # noqa: E402

out, names = sys.argv[1], sys.argv[2:]
shapes = [json.load(open(os.path.join(LIB, n + ".json"))) for n in names]
contact_sheet(shapes, out, cols=min(4, len(shapes)), cell=360, label=24)

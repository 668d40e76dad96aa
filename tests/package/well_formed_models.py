#!/usr/bin/env python3
"""Every shipped URDF is well-formed XML to a strict parser (expat), not only to the lenient one
dyra reads it with: a user's own tools (xacro, check_urdf, MuJoCo's compiler) must take the files
too. Usage: well_formed_models.py MODELS_DIR"""
import pathlib
import sys
import xml.etree.ElementTree as ElementTree

files = sorted(pathlib.Path(sys.argv[1]).glob("*.urdf"))
if not files:
    sys.exit(f"{sys.argv[1]}: no .urdf files found")
bad = 0
for path in files:
    try:
        ElementTree.parse(path)
        print(f"ok {path.name}")
    except ElementTree.ParseError as error:
        print(f"{path}: not well-formed XML: {error}")
        bad += 1
sys.exit(1 if bad else 0)

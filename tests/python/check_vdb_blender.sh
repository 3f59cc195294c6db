#!/usr/bin/env bash
# Imports a baked probe volume into Blender headless and checks that Blender lists every grid with
# its type. Skips (exit 77) with a note where Blender is not installed: apt-get install blender.
# Usage: check_vdb_blender.sh SHBAKE SOURCE_DIR
set -euo pipefail
if ! command -v blender >/dev/null; then
  echo "SKIP: Blender is not installed (apt-get install blender), so the Blender import is not checked"
  exit 77
fi
shbake=$1 source=$2
dir=$(mktemp -d)
"$shbake" "$source/scenes/furnace/furnace-050.obj" --out "$dir/furnace.vdb" --voxel 0.25 --order 2 --paths 2000 --quiet
status=0
blender -b --factory-startup --python-exit-code 3 --python-expr "
import bpy, sys
bpy.ops.object.volume_import(filepath='$dir/furnace.vdb')
vol = bpy.context.active_object.data
vol.grids.load()
found = {g.name: g.data_type for g in vol.grids}
print('SHBAKE grids:', sorted(found.items()))
want = {'sh_%d' % k: 'VECTOR_FLOAT' for k in range(9)}
want['rel_error'] = 'FLOAT'
want['probe_offset'] = 'VECTOR_FLOAT'
missing = {k: v for k, v in want.items() if found.get(k) != v}
print('SHBAKE missing or wrong type:', missing)
sys.exit(3 if missing else 0)
" > "$dir/blender.log" 2>&1 || status=$?
grep SHBAKE "$dir/blender.log" || tail -20 "$dir/blender.log"
if [ "$status" -eq 0 ]; then echo "1 passed, 0 failed"; else echo "0 passed, 1 failed"; exit 1; fi

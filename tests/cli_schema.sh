#!/usr/bin/env bash
# The schemas for editors (limber schema, tools/cmd_schema.c):
#  1. schemas/limber.xsd and schemas/limber.schema.json are exactly what `limber schema --xsd`
#     and `--json` print (regenerate them with those commands after changing a block or the
#     format), and they are a valid XSD and a valid draft 2020-12 JSON Schema;
#  2. the settings the schemas list are the ones the engine knows (its own error message lists
#     them);
#  3. every diagram in the tree (diagrams/, docs/examples/, tests/ except tests/bad/) that
#     `limber check` accepts validates with `xmllint --schema` or python3-jsonschema: a schema
#     never refuses a good diagram. The files limber refuses too are reader fixtures (an include
#     cycle, a type that does not exist) and are counted, not validated; diagrams/ and
#     docs/examples/ hold none (the pieces in diagrams/subsystems/, which do not run alone, are
#     validated too). The example plugin's diagram is validated against a schema
#     generated with the plugin (and refused by the built-in one: its block type is unknown);
#  4. mistakes fail validation as they fail limber check: a misspelt parameter (XML and JSON), a
#     parameter of another type (JSON; XSD 1.0 cannot tie a parameter to its type), a misspelt
#     type, a misspelt setting, a newer schema version;
#  5. a JSON diagram may name its schema with "$schema" (editors use it, limber ignores it).
# Run by ctest as: bash cli_schema.sh path-to-limber source-dir
set -u
limber=$1
src=$2
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() {
    echo "FAIL: $*"
    fail=1
}
command -v xmllint >/dev/null || { echo "FAIL: xmllint is not installed (libxml2-utils)"; exit 1; }
"$python" -c 'import jsonschema' 2>/dev/null ||
    { echo "FAIL: $python has no jsonschema (python3-jsonschema)"; exit 1; }

# Validate JSON files against a JSON Schema; prints one line per invalid file, exits 1 if any.
cat >"$tmp/jv.py" <<'PY'
import json, sys
import jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
bad = 0
for f in sys.argv[2:]:
    errs = list(v.iter_errors(json.load(open(f))))
    if errs:
        bad = 1
        e = jsonschema.exceptions.best_match(errs)
        print(f"{f}: at /{'/'.join(map(str, e.absolute_path))}: {e.message[:200]}")
sys.exit(bad)
PY
xsd_ok() { xmllint --noout --schema "$1" "$2" >"$tmp/xmllint.log" 2>&1; }
json_ok() { "$python" "$tmp/jv.py" "$1" "$2" >"$tmp/jv.log" 2>&1; }

# 1. The checked-in schemas are current and are schemas.
for kind in xsd json; do
    file=$src/schemas/limber.$([ $kind = xsd ] && echo xsd || echo schema.json)
    if ! "$limber" schema --$kind >"$tmp/want.$kind"; then
        bad "limber schema --$kind exited with an error"
    elif ! cmp -s "$tmp/want.$kind" "$file"; then
        bad "${file#"$src"/} is not the output of 'limber schema --$kind'; regenerate it:"
        echo "  limber schema --$kind > ${file#"$src"/}"
        diff -u "$file" "$tmp/want.$kind" | head -n 30
    fi
done
xs=$src/schemas/limber.xsd
js=$src/schemas/limber.schema.json
echo '<diagram schema="1"/>' >"$tmp/min.xml"
xsd_ok "$xs" "$tmp/min.xml" || { bad "the XSD does not compile or refuses a minimal diagram"; cat "$tmp/xmllint.log"; }
echo '{"schema": 1}' >"$tmp/min.json"
json_ok "$js" "$tmp/min.json" || { bad "the JSON Schema is not valid or refuses a minimal diagram"; cat "$tmp/jv.log"; }

# 2. The settings: the engine's list (from its message about an unknown one) is the schemas'.
echo '<diagram schema="1"><simulation nosuch="1"/></diagram>' >"$tmp/setting.xml"
engine=$("$limber" check "$tmp/setting.xml" 2>&1 | sed -n 's/.*(known: \([^)]*\)).*/\1/p' | tr -d ' ')
in_json=$("$python" -c 'import json, sys; print(",".join(json.load(open(sys.argv[1]))["$defs"]["simulation"]["properties"]))' "$js")
in_xsd=$(sed -n '/<xs:complexType name="simulation">/,/<\/xs:complexType>/s/.*<xs:attribute name="\([a-z_]*\)".*/\1/p' "$xs" | paste -sd, -)
[ -n "$engine" ] && [ "$engine" = "$in_json" ] && [ "$engine" = "$in_xsd" ] ||
    bad "settings: the engine knows '$engine', the JSON Schema '$in_json', the XSD '$in_xsd'"

# The example plugin, built as a plugin author would, for its diagram and its schema.
plugdir=$tmp/plugins
mkdir -p "$plugdir"
cc -std=c11 -shared -fPIC -O1 -I"$src/engine/include" -o "$plugdir/acme.flex.so" \
    "$src/docs/examples/plugin/flex_modes.c" -lm || bad "building the example plugin"
"$limber" schema --xsd --plugin "$plugdir/acme.flex.so" >"$tmp/plugin.xsd" || bad "schema --xsd --plugin"
"$limber" schema --json --plugin "$plugdir/acme.flex.so" >"$tmp/plugin.json" || bad "schema --json --plugin"
grep -q '"block.acme.FlexModes"' "$tmp/plugin.json" || bad "the plugin's type is not in its JSON Schema"

# 3. Every good diagram of the tree validates.
valid=0 fixtures=0
json_files=() json_plugin=()
while IFS= read -r f; do
    rel=${f#"$src"/}
    uses_plugin=0
    grep -q 'library=\|"use"' "$f" && uses_plugin=1
    case $rel in
    diagrams/*/*) ;; # pieces used through src=: they do not run alone (an inport nobody drives)
    *)
        if ! LIMBER_PLUGIN_PATH=$plugdir "$limber" check "$f" >/dev/null 2>&1; then
            case $rel in
            diagrams/* | docs/examples/*) bad "limber check refuses $rel" ;;
            esac
            fixtures=$((fixtures + 1))
            continue
        fi
        ;;
    esac
    valid=$((valid + 1))
    case $f in
    *.xml)
        schema=$xs
        [ $uses_plugin = 1 ] && schema=$tmp/plugin.xsd
        xsd_ok "$schema" "$f" || { bad "$rel does not validate against ${schema##*/}"; head -n 3 "$tmp/xmllint.log"; }
        if [ $uses_plugin = 1 ] && xsd_ok "$xs" "$f"; then
            bad "$rel uses a plugin type, yet the built-in XSD accepts it"
        fi
        ;;
    *.json)
        if [ $uses_plugin = 1 ]; then json_plugin+=("$f"); else json_files+=("$f"); fi
        ;;
    esac
done < <(find "$src/diagrams" "$src/docs/examples" "$src/tests" \( -name '*.xml' -o -name '*.json' \) \
    -not -path "$src/tests/bad/*" | sort)
if [ ${#json_files[@]} -gt 0 ] && ! "$python" "$tmp/jv.py" "$js" "${json_files[@]}"; then
    bad "JSON diagrams that limber accepts do not validate (above)"
fi
if [ ${#json_plugin[@]} -gt 0 ] && ! "$python" "$tmp/jv.py" "$tmp/plugin.json" "${json_plugin[@]}"; then
    bad "JSON diagrams with plugins do not validate (above)"
fi
[ $valid -ge 40 ] || bad "only $valid diagrams were validated"

# 4. Mistakes fail the schemas, as they fail limber check.
mistake() { # file label: both limber check and the schema must refuse file
    local f=$1 label=$2 ok
    if "$limber" check "$f" >/dev/null 2>&1; then
        bad "$label: limber check accepts it"
    fi
    case $f in
    *.xml) xsd_ok "$xs" "$f" && ok=1 || ok=0 ;;
    *.json) json_ok "$js" "$f" && ok=1 || ok=0 ;;
    esac
    [ $ok = 0 ] || bad "$label: the schema accepts it"
}
pl_xml=$src/diagrams/pitch_loop.xml
pl_json=$src/diagrams/pitch_loop.json
grep -q 'name="signs"' "$pl_xml" && grep -q '"signs"' "$pl_json" || bad "pitch_loop no longer has Sum's 'signs'"
sed 's/name="signs"/name="sings"/' "$pl_xml" >"$tmp/param.xml"
mistake "$tmp/param.xml" "a misspelt parameter (XML)"
sed 's/"signs"/"sings"/' "$pl_json" >"$tmp/param.json"
mistake "$tmp/param.json" "a misspelt parameter (JSON)"
"$python" "$tmp/jv.py" "$js" "$tmp/param.json" | grep -q "sings" || bad "the JSON Schema's message does not name 'sings'"
sed 's/"signs": "+-"/"K": 2/' "$pl_json" >"$tmp/other.json"
mistake "$tmp/other.json" "a parameter of another type (JSON)"
sed 's/"TransferFcn"/"TransferFnc"/' "$pl_json" >"$tmp/type.json"
mistake "$tmp/type.json" "a misspelt type (JSON)"
sed 's/type="TransferFcn"/type="TransferFnc"/' "$pl_xml" >"$tmp/type.xml"
mistake "$tmp/type.xml" "a misspelt type (XML)"
sed 's/stop_time=/stop_tme=/' "$pl_xml" >"$tmp/setting.xml"
mistake "$tmp/setting.xml" "a misspelt setting (XML)"
sed 's/"stop_time"/"stop_tme"/' "$pl_json" >"$tmp/setting.json"
mistake "$tmp/setting.json" "a misspelt setting (JSON)"
sed 's/solver="rk4"/solver="rk5"/' "$pl_xml" >"$tmp/solver.xml"
mistake "$tmp/solver.xml" "an unknown solver (XML)"
sed 's/schema="1"/schema="2"/' "$pl_xml" >"$tmp/newer.xml"
mistake "$tmp/newer.xml" "a newer schema version (XML)"
sed 's/"schema": 1/"schema": 2/' "$pl_json" >"$tmp/newer.json"
mistake "$tmp/newer.json" "a newer schema version (JSON)"

# 5. "$schema" in a JSON diagram.
sed 's|^{|{\n  "$schema": "../schemas/limber.schema.json",|' "$pl_json" >"$tmp/dollar.json"
json_ok "$js" "$tmp/dollar.json" || bad "a diagram with \$schema does not validate"
"$limber" run "$tmp/dollar.json" -o "$tmp/dollar.csv" && "$limber" run "$pl_json" -o "$tmp/plain.csv" &&
    cmp -s "$tmp/dollar.csv" "$tmp/plain.csv" || bad "limber does not run a diagram with \$schema as without"

echo "cli_schema: schemas current; $valid diagrams validated, $fixtures reader fixtures skipped; mistakes refused"
exit $fail

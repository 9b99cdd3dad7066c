#!/usr/bin/env bash
# wheelload-dbc's command line (test protocol_wheelload_dbc_cli):
#  - --check FILE advises a command that regenerates FILE as what it is: without --dbc or
#    --markdown the kind follows FILE, and a kind that contradicts FILE is refused, so the
#    Markdown doc is never overwritten with DBC text (nor the DBC with Markdown);
#  - --out FOLDER is refused with a one-line error (it once left its temporary file in the
#    folder's parent, "/" for --out /tmp), a missing folder is an I/O error, and a successful
#    --out leaves no temporary file.
# Usage: wheelload_dbc_cli.sh WHEELLOAD_DBC SOURCE_DIR OUT_DIR
set -uo pipefail
bin="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
md="$src/docs/protocol-frames.md"
dbc="$src/firmware/protocol/wheelload.dbc"

# (a) --check on the Markdown doc without --markdown: it is current, so it passes.
cp "$md" "$out/frames.md"
"$bin" --check "$out/frames.md" 2> "$out/err" || fail "--check of a current frames.md without --markdown: $(cat "$out/err")"
cp "$dbc" "$out/wl.dbc"
"$bin" --check "$out/wl.dbc" 2> "$out/err" || fail "--check of a current DBC without --dbc: $(cat "$out/err")"
# A stale doc: the advice regenerates Markdown, and following it gives the doc back.
sed '$d' "$md" > "$out/frames.md"
"$bin" --check "$out/frames.md" 2> "$out/err"; rc=$?
[ $rc -eq 1 ] || fail "--check of a stale frames.md: exit status $rc (expected 1): $(cat "$out/err")"
advice=$(grep -A1 '^Regenerate it with:' "$out/err" | tail -1)
case "$advice" in
  *" --markdown --out $out/frames.md") ;;
  *) fail "--check frames.md advises: '$advice'" ;;
esac
eval "$advice" || fail "the advised command failed: $advice"
cmp -s "$md" "$out/frames.md" || fail "the advised command did not give the Markdown doc back: $(head -2 "$out/frames.md")"
# The same by content, for a file without an extension.
sed '$d' "$md" > "$out/frames"
"$bin" --check "$out/frames" 2> "$out/err"
grep -q -- "--markdown --out $out/frames\$" "$out/err" || fail "--check of a Markdown file without extension: $(cat "$out/err")"
# A contradicting kind is refused (exit 2), for --check and for --out, and nothing is written.
"$bin" --dbc --check "$out/frames.md" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--dbc --check frames.md: exit status $rc (expected 2): $(cat "$out/err")"
grep -qF "wheelload-dbc: --check $out/frames.md holds the Markdown frame table (by its name or content), but --dbc asks for the DBC: give --markdown, or another file" "$out/err" \
  || fail "--dbc --check frames.md: $(cat "$out/err")"
"$bin" --dbc --out "$out/frames.md" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--dbc --out frames.md: exit status $rc (expected 2)"
cmp -s "$md" "$out/frames.md" || fail "--dbc --out frames.md changed the Markdown file"
"$bin" --markdown --out "$out/wl.dbc" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--markdown --out wl.dbc: exit status $rc (expected 2)"
cmp -s "$dbc" "$out/wl.dbc" || fail "--markdown --out wl.dbc changed the DBC"
# --out FILE.md without a kind writes Markdown; a new file of no known kind gets the DBC (the default).
"$bin" --out "$out/new.md" && cmp -s "$md" "$out/new.md" || fail "--out new.md does not write the Markdown table"
"$bin" --out "$out/new-db" && cmp -s "$dbc" "$out/new-db" || fail "--out new-db does not write the DBC"

# (b) --out a folder: refused (exit 2), nothing written in it or beside it.
mkdir -p "$out/dir"
"$bin" --out "$out/dir" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--out FOLDER: exit status $rc (expected 2): $(cat "$out/err")"
grep -qx "wheelload-dbc: --out $out/dir: is a folder, not a file" "$out/err" || fail "--out FOLDER: $(cat "$out/err")"
"$bin" --out "$out/dir/" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--out FOLDER/: exit status $rc (expected 2): $(cat "$out/err")"
"$bin" --out "$out/nodir/" 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "--out MISSING/: exit status $rc (expected 2): $(cat "$out/err")"
grep -qx "wheelload-dbc: --out $out/nodir/: is a folder, not a file" "$out/err" || fail "--out MISSING/: $(cat "$out/err")"
[ ! -e "$out/nodir" ] || fail "--out MISSING/ created something"
"$bin" --out "$out/nodir/x.dbc" 2> "$out/err"; rc=$?
[ $rc -eq 4 ] || fail "--out into a missing folder: exit status $rc (expected 4): $(cat "$out/err")"
grep -qx "wheelload-dbc: cannot create $out/nodir/x.dbc: no folder $out/nodir" "$out/err" || fail "missing folder: $(cat "$out/err")"
"$bin" --check "$out/dir" 2> "$out/err"; rc=$?
[ $rc -eq 4 ] || fail "--check FOLDER: exit status $rc (expected 4): $(cat "$out/err")"
grep -qF "is a folder, not a file" "$out/err" || fail "--check FOLDER: $(cat "$out/err")"
[ -z "$(ls -A "$out/dir")" ] || fail "something was left in the folder: $(ls -A "$out/dir")"
left=$(ls -A "$out" | grep -E '\.tmp\.' || true)
[ -z "$left" ] || fail "temporary files left: $left"
# The standard options.
"$bin" --version | grep -q '^wheelload-dbc [0-9]' || fail "--version: $("$bin" --version 2>&1)"
"$bin" --bogus 2> "$out/err"; rc=$?
[ $rc -eq 2 ] || fail "an unknown option: exit status $rc (expected 2)"
echo "--check advice by kind, contradicting kinds refused, --out folder refused, no temporary files left"

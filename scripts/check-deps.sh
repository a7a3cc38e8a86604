#!/usr/bin/env bash
# check-deps.sh BUILD_DIR: would a fresh Debian machine have every package this build and its
# tests used? Collects the system files the build read (headers from the compiler's dependency
# output, CMake package files, linked and loaded libraries) and the programs the build and the
# tests run, maps them to Debian packages with dpkg -S, and checks that each package is reached
# from scripts/install-deps.sh's PACKAGES under Depends/Pre-Depends alone (install-deps uses
# --no-install-recommends), or is Essential/Priority: required (in every base image).
# Needs no apt lists: only dpkg's database of this (fully installed) machine.
#   PENUMBRA_INSTALL_DEPS=FILE  read PACKAGES from FILE instead (to test this check itself)
# Exit 0: all reached; 1: a fresh machine lacks some package (each printed with an example).
set -euo pipefail
[ $# -eq 1 ] && [ -f "$1/CMakeCache.txt" ] || { echo "usage: $0 BUILD_DIR (configured, built)" >&2; exit 2; }
B=$(realpath "$1") SRC=$(realpath "$(dirname "$0")/..")
DEPS_SH=${PENUMBRA_INSTALL_DEPS:-$SRC/scripts/install-deps.sh}
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
note() { echo "check-deps: note: $*" >&2; }
: > "$T/need"; : > "$T/progs"   # need: KIND<TAB>PATH<TAB>EXAMPLE; progs: NAME-OR-PATH<TAB>EXAMPLE

# --- 1. Files the build read -----------------------------------------------------------------
# Headers: ninja's deps log (read-only), else the compilers' make-style *.d files.
ninja -C "$B" -t deps 2>/dev/null | awk '/^[ \t]+\//{print $1}' > "$T/h" || true
[ -s "$T/h" ] || find "$B" -name '*.d' -exec cat {} + 2>/dev/null | tr ' \\' '\n\n' | sed 's/:$//' \
  | grep '^/' > "$T/h" || true
[ -s "$T/h" ] || { echo "check-deps: no compiler dependency information in $B (not built?)" >&2; exit 2; }
sort -u "$T/h" | awk '{print "header\t" $0 "\t" $0}' >> "$T/need"
# CMake package files configure read (find_package configs): the inputs of build.ninja's rerun rule.
awk '/^build build\.ninja: RERUN_CMAKE/ {f = 1}
     f {for (i = 1; i <= NF; i++) if ($i ~ /^\/usr\//) print "cmake\t" $i "\t" $i; if (!/\$$/) f = 0}' \
  "$B/build.ninja" 2>/dev/null | sort -u >> "$T/need" || true
# Libraries on the link lines: absolute /usr paths, and -lNAME looked up in the system dirs.
multiarch=/usr/lib/$(uname -m)-linux-gnu
grep -hE '^\s+LINK_LIBRARIES = ' "$B/build.ninja" 2>/dev/null | tr ' ' '\n' | sort -u | while read -r t; do
  case $t in
    /usr/*.so|/usr/*.so.*|/usr/*.a) printf 'library\t%s\t%s (link line)\n' "$t" "$t" ;;
    -l?*) for f in "$multiarch/lib${t#-l}.so" "$multiarch/lib${t#-l}.a" "/usr/lib/lib${t#-l}.so"; do
            [ -e "$f" ] && { printf 'library\t%s\t%s (link line %s)\n' "$f" "$f" "$t"; break; }; done ;;
  esac
done >> "$T/need" || true
# Shared libraries the built executables/libraries load (ldd; ELF files only, not ar archives).
find "$B/bin" "$B/lib" -type f 2>/dev/null | sort | while read -r f; do
  [ "$(head -c 4 "$f" | tail -c 3)" = ELF ] || continue
  ldd "$f" 2>/dev/null | awk -v who="${f#"$B"/}" '
    /not found/ {print "check-deps: note: " who " needs " $1 ", not found here" > "/dev/stderr"; next}
    {for (i = 1; i <= NF; i++) if ($i ~ /^\//) print "library\t" $i "\t" $i " (" who ")"}'
done >> "$T/need" || true

# --- 2. Programs the build and the tests run --------------------------------------------------
# Test commands from ctest's JSON (read with awk: no jq needed): argv[0] of every test, and for
# `cmake -DX=... -P script` tests the -D values ('|'/';' lists too) that are paths under /usr.
# (ctest runs on a copy of the CTestTestfile.cmake tree: it writes Testing/Temporary/LastTest.log.)
mkdir "$T/ct"; (cd "$B" && find . -name CTestTestfile.cmake -exec cp --parents {} "$T/ct" \;)
ctest --test-dir "$T/ct" --show-only=json-v1 2>/dev/null | awk '
  /"command" *: *\[? *$/ {if ($0 !~ /\[/) getline; if ($0 ~ /\[ *$/) {inc = 1; n = 0; out = ""}; next}
  inc && /^[ \t]*\]/ {inc = 0; pend = 1; next}
  inc {s = $0; sub(/^[ \t]*"/, "", s); sub(/",?[ \t]*$/, "", s); gsub(/\\"/, "\"", s); gsub(/\\\//, "/", s)
       if (++n == 1) out = s "\n"
       else if (s ~ /^-D[A-Za-z0-9_]+=/) { sub(/^-D[^=]*=/, "", s); m = split(s, a, /[|;]/)
         for (i = 1; i <= m; i++) if (a[i] ~ /^\/usr\//) out = out a[i] "\n" } }
  pend && /"name" *:/ {nm = $0; sub(/^[^:]*: *"/, "", nm); sub(/",?[ \t]*$/, "", nm)
       m = split(out, a, "\n"); for (i = 1; i < m; i++) print a[i] "\ttest " nm; pend = 0}' \
  >> "$T/progs" || true
# find_program results and other tool paths configure stored in the cache (compiler, glslang ...).
sed -nE 's|^([A-Za-z_][A-Za-z0-9_]*):[A-Z]+=(/usr/.*)$|\2\tCMakeCache \1|p' "$B/CMakeCache.txt" >> "$T/progs"
# Programs named in the sources: find_program(VAR [NAMES] name...) in any CMake file (an optional
# one that is missing silently skips its tests), `COMMAND name` / `COMMAND ${loopvar}` over a
# foreach(loopvar a b) list in the tests' CMake scripts.
{ git -C "$SRC" ls-files 2>/dev/null || (cd "$SRC" && find . -path './build*' -prune -o -type f -print | cut -c3-); } \
  | grep -E '(^|/)CMakeLists\.txt$|\.cmake$' > "$T/cmakefiles" || true
while read -r f; do
  sed -nE 's/.*find_program\( *[A-Za-z0-9_]+ +(NAMES +)?([^)]*).*/\2/p' "$SRC/$f" | awk -v f="$f" '
    {for (i = 1; i <= NF && $i !~ /^[A-Z_]+$/; i++)       # names end at REQUIRED, HINTS, PATHS ...
       if ($i ~ /^[A-Za-z0-9][A-Za-z0-9._+-]*$/) print $i "\tfind_program in " f}'
  case $f in tests/*.cmake) awk -v f="$f" '
    /foreach *\(/ {s = $0; sub(/.*foreach *\( */, "", s); sub(/\).*/, "", s); n = split(s, a, " ")
                   items[a[1]] = ""; for (i = 2; i <= n; i++) items[a[1]] = items[a[1]] " " a[i]}
    {s = $0; while (match(s, /COMMAND +[^ )]+/)) {
       w = substr(s, RSTART, RLENGTH); sub(/COMMAND +/, "", w); s = substr(s, RSTART + RLENGTH)
       if (w ~ /^\$\{.*\}$/) { v = substr(w, 3, length(w) - 3); if (v in items) { n = split(items[v], a, " ")
                               for (i = 1; i <= n; i++) print a[i] "\t" f }; continue }
       if (w ~ /^[A-Za-z0-9][A-Za-z0-9._+-]*$/) print w "\t" f } }' "$SRC/$f" ;; esac
done < "$T/cmakefiles" >> "$T/progs"
# Shell scripts under scripts/: the first word of each command (line start, after | && || ; $( ),
# skipping VAR=value prefixes; only words that name a program on PATH count). This script itself
# is left out (its awk/sed text would confuse the scan); its own tools are listed instead.
for f in "$SRC"/scripts/*.sh; do
  [ "$(basename "$f")" = check-deps.sh ] && continue
  grep -vE '^\s*#' "$f" | sed -E "s/'[^']*'//g; s/(\\\$\(|\|\||&&|[|;\`])/\n/g" | awk -v f="${f#"$SRC"/}" '
    {for (i = 1; i <= NF && $i ~ /^[A-Za-z_][A-Za-z0-9_]*=/; i++); w = $i; sub(/[)"]+$/, "", w)
     if (w ~ /^[a-z][A-Za-z0-9._+-]*$/) print w "\t" f}'
done >> "$T/progs"
printf '%s\tcheck-deps.sh\n' ninja ctest ldd dpkg dpkg-query awk sed grep find realpath >> "$T/progs"
# Resolve names with PATH; keep regular executable files (not libraries). xvfb-run is a shell
# script: it runs Xvfb and xauth (xauth is only a Recommends of xvfb), mcookie and getopt.
declare -A seen=()
while IFS=$'\t' read -r p ex; do
  if [[ $p != /* ]]; then   # a bare name: only sources and xvfb-run's needs are worth a note when absent
    q=$(type -P "$p") || { [[ $ex =~ ^(find_program|tests/|via) ]] && note "$p ($ex) is not on PATH"; continue; }; p=$q
  fi
  [ -f "$p" ] && [ -x "$p" ] && [ -z "${seen[$p]:-}" ] && [[ $p != *.so && $p != *.so.* ]] || continue
  seen[$p]=1; printf 'program\t%s\t%s (%s)\n' "$p" "$p" "$ex" >> "$T/need"
  if [ "$(basename "$p")" = xvfb-run ]; then
    for x in Xvfb xauth mcookie getopt; do printf '%s\tvia xvfb-run\n' "$x" >> "$T/progs"; done
  fi
done < "$T/progs"

# --- 3. Owners: dpkg -S on the path and its realpath, each in both /usr-merge spellings -------
awk -F'\t' '!seen[$1 FS $2]++' "$T/need" > "$T/n1"
cut -f2 "$T/n1" | xargs -r -d '\n' realpath -m -- > "$T/real"
paste "$T/n1" "$T/real" | awk -F'\t' -v OFS='\t' '
  function alt(p) { if (p ~ /^\/usr\/(bin|sbin|lib|lib32|lib64|libx32)\//) return substr(p, 5)
                    if (p ~ /^\/(bin|sbin|lib|lib32|lib64|libx32)\//) return "/usr" p; return p }
  {print $1, $2, $3, $2 " " alt($2) " " $4 " " alt($4)}' > "$T/n2"
cut -f4 "$T/n2" | tr ' ' '\n' | sort -u | xargs -r -d '\n' dpkg -S 2>/dev/null | grep -v '^diversion by' \
  > "$T/owners" || true
# -> KIND<TAB>PATH<TAB>EXAMPLE<TAB>PKG... ; unowned system files are noted, others (build tree) ignored
awk -F'\t' -v OFS='\t' '
  FNR == NR {i = index($0, ": "); p = substr($0, i + 2); n = split(substr($0, 1, i - 1), a, ", ")
             for (j = 1; j <= n; j++) { sub(/:.*/, "", a[j]); own[p] = own[p] " " a[j] }; next}
  {n = split($4, c, " "); s = ""; for (j = 1; j <= n; j++) s = s own[c[j]]
   if (s != "") print $1, $2, $3, s
   else if ($2 ~ /^\/(usr|lib|lib64|bin|sbin|etc|opt)\//) print "check-deps: note: no package owns " $3 > "/dev/stderr"
  }' "$T/owners" "$T/n2" > "$T/owned"

# --- 4. Closure of PACKAGES under Depends + Pre-Depends, plus Essential / Priority: required ---
[ -f "$DEPS_SH" ] || { echo "check-deps: no $DEPS_SH" >&2; exit 2; }
# shellcheck disable=SC2016  # evaluate just the PACKAGES=( ... ) block, as install-deps.sh would
bash -c 'eval "$(sed -n "/^PACKAGES=(/,/^)/p" "$1")"; printf "%s\n" "${PACKAGES[@]}"' _ "$DEPS_SH" > "$T/want"
grep -q . "$T/want" || { echo "check-deps: no PACKAGES=( ... ) list in $DEPS_SH" >&2; exit 2; }
fmt='${db:Status-Abbrev}\t${Package}\t${Essential}\t${Priority}\t${Provides}\t${Depends}, ${Pre-Depends}\n'
dpkg-query -W -f="$fmt" > "$T/db"          # every package dpkg knows; the awk keeps the installed ones
awk -F'\t' '
  function clean(s) { gsub(/\([^)]*\)|\[[^]]*\]|<[^>]*>/, "", s); gsub(/[ \t]/, "", s); sub(/:.*/, "", s); return s }
  function add(p) { if (!(p in in_cl)) { in_cl[p] = 1; q[++nq] = p } }
  function take(d,   n, t, pp) {                     # d: a real installed package, or a virtual one
    if (d in inst) { add(d); return 1 }
    if (d in prov) { n = split(prov[d], pp, " "); for (t = 1; t <= n; t++) add(pp[t]); return 1 }
    return 0 }
  FNR == NR {want[$1] = 1; next}
  substr($1, 2, 1) != "i" {next}                       # installed (ii/hi) packages only
  {inst[$2] = 1; dep[$2] = dep[$2] "," $6; if ($3 == "yes" || $4 == "required") add($2)
   n = split($5, a, ","); for (i = 1; i <= n; i++) if ((v = clean(a[i])) != "") prov[v] = prov[v] " " $2}
  END {for (p in want) if (!take(p)) print "check-deps: note: " p " (install-deps) is not installed" > "/dev/stderr"
       for (k = 1; k <= nq; k++) { n = split(dep[q[k]], cl, ",")
         for (i = 1; i <= n; i++) { m = split(cl[i], alts, "|")    # first installed alternative wins
           for (j = 1; j <= m; j++) if ((d = clean(alts[j])) != "" && take(d)) break } }
       for (p in in_cl) print p}' "$T/want" "$T/db" > "$T/closure"

# --- 5. Report ---------------------------------------------------------------------------------
awk -F'\t' '
  FNR == NR {cl[$1] = 1; next}
  {kinds[$1]++; n = split($4, a, " "); for (i = 1; i <= n; i++) { pk[a[i]] = 1
     if (!(a[i] in cl) && !(a[i] in miss)) { miss[a[i]] = $3; order[++nm] = a[i] } } }
  END {for (p in pk) np++
       if (nm) { print "check-deps: a fresh machine (install-deps.sh, no Recommends) would lack:"
                 for (i = 1; i <= nm; i++) printf "  %-28s e.g. %s\n", order[i], miss[order[i]]; exit 1 }
       printf "check-deps: %d headers, %d cmake files, %d libraries, %d programs from %d packages; %s\n",
              kinds["header"], kinds["cmake"], kinds["library"], kinds["program"], np, "all reached from install-deps"
      }' "$T/closure" "$T/owned"

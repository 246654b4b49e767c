# Shared by the sweep test scripts: checks that count, and JSON by grep
# (cJSON_Print writes one key per line), so no jq is needed.
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
expect() { # description command...
    local what="$1"; shift
    if "$@"; then ok; else bad "$what"; fi
}
# json_num FILE KEY: the first number under "KEY":
json_num() { grep -m1 -E "\"$2\":" "$1" | sed -E 's/.*:[[:space:]]*([^,]*),?$/\1/'; }
# run_field FILE RUN KEY: KEY of the run named RUN in a sweep.json
run_field() {
    awk -v run="$2" -v key="\"$3\":" '
        $1 == "\"name\":" { gsub(/[",]/, "", $2); cur = $2 }
        cur == run && $1 == key { $1 = ""; sub(/^ +/, ""); gsub(/^"|",?$|,$/, ""); print; exit }' "$1"
}
finish() {
    echo "$pass checks passed, $fail failed"
    [ "$fail" -eq 0 ]
}
# unseal FILE: drop the checksum of a summary.json before editing it by
# hand; it then counts as a summary written before summaries were sealed
# (complete, so still a result; docs/reliability.md)
unseal() {
    awk '{ line[NR] = $0 }
         END { for (i = 1; i <= NR; i++) if (line[i] ~ /^[[:space:]]*"checksum":/) { drop[i] = 1; sub(/,[[:space:]]*$/, "", line[i - 1]) }
               for (i = 1; i <= NR; i++) if (!drop[i]) print line[i] }' "$1" >"$1.unsealed" && mv "$1.unsealed" "$1"
}

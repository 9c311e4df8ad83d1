#!/bin/sh
# Lists functions longer than N lines (default 80) in the given folders, longest first.
n=${N:-80}
ctags -R --languages=C++,CUDA --langmap=C++:+.cu.cuh --kinds-C++=f --fields=+ne -x --_xformat='%{input}:%{line}:%{end}:%{name}' "$@" 2>/dev/null |
awk -F: -v n="$n" '$3 != "" { len = $3 - $2 + 1; if (len > n) printf "%5d %s:%d %s\n", len, $1, $2, $4 }' | sort -rn

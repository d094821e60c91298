#!/bin/sh
# The command line as users expect it (issue 19, items 1 and 4): help and
# version, --opt=value, exact option names with suggestions, one error line per
# mistake, stdin scenes, the output never onto its input, warnings, the 1 GB
# limit, --max-rows, signals, progress lines, the table's --dt-out, generated
# scenes built in memory, write errors.
#   test_cli_options.sh KANESIM SCENE_DIR WORKDIR VERSION CASE
set -u
cli=$1; scenes=$2; work=$3; version=$4; case=$5
mkdir -p "$work" && cd "$work" || exit 2
rm -f ./*.csv ./*.txt ./*.json
fail() { echo "FAIL: $*" >&2; exit 1; }
rhombic=$scenes/rhombic_linkage.json

# Run the CLI with the arguments; stdout in out.txt, stderr in err.txt, status in $rc.
k() { "$cli" "$@" > out.txt 2> err.txt; rc=$?; }

# The last k exited 1 with nothing on stdout and exactly one stderr line matching $1 (grep -E).
one_error() { # $1 = pattern   $2 = what ran
  [ "$rc" = 1 ] || fail "$2: exit status $rc, not 1 ($(cat err.txt))"
  [ -s out.txt ] && fail "$2: printed on stdout: $(head -2 out.txt)"
  [ "$(wc -l < err.txt)" = 1 ] || fail "$2: not one line on stderr: $(cat err.txt)"
  grep -qE -- "$1" err.txt || fail "$2: the line is not '$1': $(cat err.txt)"
}

# Every line of CSV file $1 has as many fields as its header and ends with a newline.
complete_csv() { # $1 = file   $2 = what ran
  [ -s "$1" ] || fail "$2: $1 is empty"
  [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ] || fail "$2: $1 does not end with a newline"
  awk -F, 'NR == 1 { n = NF } NF != n { exit 1 }' "$1" || fail "$2: $1 has a partial row"
}

# Start `kanesim run ARGS` in the background with stderr in err.txt; wait until
# file $1 has $2 lines (30 s at most); the pid in $pid.
start_run() { # $1 = file to watch   $2 = lines   then the run's arguments
  f=$1; n=$2; shift 2
  "$cli" run "$@" 2> err.txt &
  pid=$!
  i=0
  while [ "$(cat "$f" 2> /dev/null | wc -l)" -lt "$n" ]; do
    i=$((i + 1)); [ $i -lt 300 ] || { kill -KILL $pid; fail "$f: not $n lines after 30 s"; }
    sleep 0.1
  done
}

case $case in
help)
  # -h, --help and `help CMD` print the command's own usage on stdout, exit 0
  for c in run check gen putd convert; do
    k "$c" --help; [ $rc = 0 ] || fail "$c --help: exit $rc: $(cat err.txt)"
    head -1 out.txt | grep -q "^usage: kanesim $c" || fail "$c --help: $(head -1 out.txt)"
    [ -s err.txt ] && fail "$c --help: stderr $(cat err.txt)"
    cp out.txt help_long.txt
    k "$c" -h; [ $rc = 0 ] && cmp -s out.txt help_long.txt || fail "$c -h differs from $c --help"
    k help "$c"; [ $rc = 0 ] && cmp -s out.txt help_long.txt || fail "help $c differs from $c --help"
  done
  # run's help names every option it takes
  k run --help
  for o in --t-end --rtol --atol --dt-out -o --output --reactions --threads --formulation --integrator --no-planar \
           --ordering --max-rows --force --stats --progress --no-progress --quiet --help --version; do
    grep -q -- "$o\\b" out.txt || fail "run --help does not name $o"
  done
  grep -q 'gen:chain:n=N' out.txt && grep -q "'-'" out.txt || fail "run --help: no stdin / gen: scenes"
  # the global help: help, -h, --help alike, every command named
  k help; [ $rc = 0 ] || fail "help: exit $rc"
  cp out.txt global.txt
  for h in -h --help; do k $h; [ $rc = 0 ] && cmp -s out.txt global.txt || fail "kanesim $h differs from help"; done
  for c in run check gen putd convert help version; do grep -q "^  $c\\b\\|, $c\\b\\|^  $c " global.txt || fail "help: no $c"; done
  k help frobnicate; one_error "^error: unknown command 'frobnicate' \\(try 'kanesim --help'\\)$" "help frobnicate"
  k help run check; one_error "^error: help: one COMMAND only" "help run check"
  ;;
version)
  # -V, --version, version, and each command's -V / --version: "kanesim X.Y.Z", the project's version
  for args in -V --version version "run -V" "run --version" "check -V" "check --version" "putd -V" "gen --version"; do
    k $args; [ $rc = 0 ] || fail "$args: exit $rc"
    [ "$(cat out.txt)" = "kanesim $version" ] || fail "$args: '$(cat out.txt)', not 'kanesim $version'"
    [ -s err.txt ] && fail "$args: stderr $(cat err.txt)"
  done
  k version extra; one_error "^error: version takes no arguments$" "version extra"
  ;;
option_forms)
  # --opt=value and --opt value give the same CSV, byte for byte; -oFILE and
  # --output=FILE as -o FILE; options before or after the scene; "--" ends options
  set -- --t-end 0.3 --dt-out 0.05 --rtol 1e-7 --atol 1e-9 --formulation maximal --integrator bdf --threads 1 \
         --ordering amd --max-rows 5
  "$cli" run "$rhombic" "$@" --reactions -o sep.csv 2> err.txt || fail "separate values: $(cat err.txt)"
  eq=""; while [ $# -gt 0 ]; do eq="$eq $1=$2"; shift 2; done
  "$cli" run "$rhombic" $eq --reactions --output=eq.csv 2> err.txt || fail "--opt=value: $(cat err.txt)"
  cmp sep.csv eq.csv || fail "--opt=value and --opt value differ"
  [ "$(wc -l < sep.csv)" = 6 ] || fail "--max-rows 5: $(wc -l < sep.csv) lines"
  "$cli" run $eq --reactions -oshort.csv -- "$rhombic" 2> err.txt || fail "-oFILE --: $(cat err.txt)"
  cmp sep.csv short.csv || fail "-oFILE, the scene after -- differ"
  # different values do change the output (the options are read)
  "$cli" run "$rhombic" --t-end=0.3 --dt-out=0.1 -o other.csv 2> err.txt || fail "other: $(cat err.txt)"
  cmp -s sep.csv other.csv && fail "--dt-out=0.1 gave the same CSV as 0.05"
  # gen and putd: the same
  "$cli" gen tree --depth 3 --branching 2 > t1.json && "$cli" gen tree --depth=3 -branching 2 > t2.json \
    && cmp t1.json t2.json || fail "gen tree --depth=3 -branching 2"
  "$cli" gen chain -n 4 > c1.json && "$cli" gen chain --n=4 > c2.json && cmp c1.json c2.json || fail "gen chain -n / --n="
  "$cli" putd --matrix "1,2;3,4" --variant seed > p1.txt && "$cli" putd --matrix="1,2;3,4" --variant=seed > p2.txt \
    && cmp p1.txt p2.txt || fail "putd --matrix="
  ;;
unknown_options)
  # an unknown option: one line, the closest option suggested when one is close
  k run "$rhombic" --tend 1;     one_error "^error: run: unknown option '--tend' \\(did you mean '--t-end'\\?\\)$" "--tend"
  k run "$rhombic" --reaction;   one_error "^error: run: unknown option '--reaction' \\(did you mean '--reactions'\\?\\)$" "--reaction"
  k run "$rhombic" --t_end=2;    one_error "^error: run: unknown option '--t_end' \\(did you mean '--t-end'\\?\\)$" "--t_end=2"
  k run "$rhombic" -tend 1;      one_error "^error: run: unknown option '-tend' \\(did you mean '--t-end'\\?\\)$" "-tend"
  k run "$rhombic" --treads 2;   one_error "did you mean '--threads'\\?\\)$" "--treads"
  k run "$rhombic" --form joint; one_error "did you mean '--formulation'\\?\\)$" "--form (a prefix is not taken)"
  k run "$rhombic" --frobnicate; one_error "^error: run: unknown option '--frobnicate' \\(see 'kanesim run --help'\\)$" "--frobnicate"
  k run "$rhombic" -x;           one_error "^error: run: unknown option '-x' \\(see 'kanesim run --help'\\)$" "-x"
  k run "$rhombic" --reactions=1; one_error "^error: run: option '--reactions' takes no value$" "--reactions=1"
  k run "$rhombic" --t-end;      one_error "^error: run: --t-end needs a value$" "--t-end without a value"
  k run "$rhombic" -o;           one_error "^error: run: -o needs a value$" "-o without a value"
  k check "$rhombic" --strikt;   one_error "^error: check: unknown option '--strikt' \\(did you mean '--strict'\\?\\)$" "check --strikt"
  k check --hepl;                one_error "^error: check: unknown option '--hepl' \\(did you mean '--help'\\?\\)$" "check --hepl"
  k gen chain --m 3;             one_error "^error: gen: unknown option '--m' \\(did you mean '--n'\\?\\)$" "gen chain --m"
  k gen tree --dept 3 --branching 2; one_error "did you mean '--depth'\\?\\)$" "gen tree --dept"
  k gen chian --n 3;             one_error "^error: gen: unknown generator 'chian' \\(did you mean 'chain'\\?\\)$" "gen chian"
  k putd --matrx "1,2";          one_error "^error: putd: unknown option '--matrx' \\(did you mean '--matrix'\\?\\)$" "putd --matrx"
  k rn;                          one_error "^error: unknown command 'rn' \\(did you mean 'run'\\?\\)$" "rn"
  k chek "$rhombic";             one_error "^error: unknown command 'chek' \\(did you mean 'check'\\?\\)$" "chek"
  ;;
one_error)
  # one line per mistake, exit 1, nothing run
  k run "$rhombic" --threads 0;     one_error "^error: run: --threads needs a whole number 1\\.\\.1024, got '0'$" "--threads 0"
  k run "$rhombic" --threads 1.5;   one_error "^error: run: --threads needs a whole number" "--threads 1.5"
  k run "$rhombic" --threads=;      one_error "^error: run: --threads needs a whole number 1\\.\\.1024, got ''$" "--threads="
  k run "$rhombic" --rtol abc;      one_error "^error: run: --rtol needs a positive number, got 'abc'$" "--rtol abc"
  k run "$rhombic" --t-end -o x.csv; one_error "^error: run: --t-end needs a positive number, got '-o'$" "--t-end -o"
  k run "$rhombic" --max-rows 0;    one_error "^error: run: --max-rows needs a whole number 1\\.\\." "--max-rows 0"
  k run "$rhombic" --progress=0;    one_error "^error: run: --progress needs a positive number, got '0'$" "--progress=0"
  k run "$rhombic" --formulation x; one_error "^error: run: --formulation must be joint, maximal, reduced or auto, got 'x'$" "--formulation x"
  k run "$rhombic" "$rhombic";      one_error "^error: run: more than one scene given" "two scenes"
  k check;                          one_error "^error: check: usage: kanesim check SCENE.json$" "check without a scene"
  [ -e x.csv ] && fail "--t-end -o x.csv wrote x.csv"
  ;;
stdin)
  # '-' reads the scene from standard input: the same CSV and check as the file
  "$cli" gen chain --n 5 > chain5.json
  "$cli" gen chain --n 5 | "$cli" run - -o pipe.csv --t-end 0.2 2> err.txt || fail "run -: $(cat err.txt)"
  "$cli" run chain5.json -o file.csv --t-end 0.2 || fail "run chain5.json"
  cmp pipe.csv file.csv || fail "run - differs from the file"
  "$cli" check - < chain5.json > c1.txt && "$cli" check chain5.json > c2.txt && cmp c1.txt c2.txt || fail "check - differs"
  "$cli" run - --t-end 0.2 < chain5.json > t1.txt && "$cli" run chain5.json --t-end 0.2 > t2.txt && cmp t1.txt t2.txt \
    || fail "the table of run - differs"
  # errors name <stdin>
  printf '{"bodies": [\n  {"name": "a", "mass": 1,}\n]}\n' > bad.json
  "$cli" check - < bad.json > out.txt 2> err.txt; rc=$?
  one_error "^error: <stdin>:2:[0-9]+: malformed JSON" "check - of malformed JSON"
  "$cli" run - -o x.csv < /dev/null > out.txt 2> err.txt; rc=$?
  one_error "^error: <stdin>" "run - of nothing"
  ;;
same_file)
  # the output is never the scene: by name, through a symbolic or a hard link, or the scene on stdin
  cp "$rhombic" scene.json; cp scene.json orig.json
  ln -sf scene.json link.csv; ln -f scene.json hard.csv; mkdir -p sub
  for o in scene.json ./scene.json link.csv hard.csv "sub/../scene.json" "$PWD/scene.json"; do
    k run scene.json -o "$o"
    one_error "^error: run: the output '$o' is the scene file 'scene.json' \\(the same file\\); refusing to overwrite it$" "-o $o"
    cmp -s scene.json orig.json || fail "-o $o: the scene was changed"
  done
  "$cli" run - -o scene.json < scene.json > out.txt 2> err.txt; rc=$?
  one_error "^error: run: the output 'scene.json' is the scene given on standard input \\(the same file\\)" "run - < scene.json -o scene.json"
  cmp -s scene.json orig.json || fail "stdin: the scene was changed"
  # another file is written, and a symbolic link to another file is followed
  k run scene.json -o other.csv --t-end 0.1; [ $rc = 0 ] || fail "-o other.csv: $(cat err.txt)"
  ln -sf other.csv to_other.csv
  k run scene.json -o to_other.csv --t-end 0.1; [ $rc = 0 ] || fail "-o to_other.csv: $(cat err.txt)"
  ;;
warnings)
  # one warning line each on stderr; the run goes on and writes its CSV
  cores=$(nproc)
  k run "$rhombic" --threads $((cores + 1)) --t-end 0.05 -o more.csv
  [ $rc = 0 ] || fail "--threads $((cores + 1)): exit $rc"
  [ "$(wc -l < err.txt)" = 1 ] && grep -qE "^warning: run: --threads $((cores + 1)) is more than the $cores cores? this process may use" err.txt \
    || fail "--threads $((cores + 1)) on $cores cores: $(cat err.txt)"
  complete_csv more.csv "--threads $((cores + 1))"
  k run "$rhombic" --threads $cores --t-end 0.05 -o equal.csv
  [ $rc = 0 ] && [ ! -s err.txt ] || fail "--threads $cores on $cores cores: $(cat err.txt)"
  if taskset -c 0 true 2> /dev/null; then # on one core of the affinity mask
    taskset -c 0 "$cli" run "$rhombic" --threads 2 --t-end 0.05 -o one.csv > out.txt 2> err.txt || fail "taskset: exit $?"
    [ "$(wc -l < err.txt)" = 1 ] && grep -qx "warning: run: --threads 2 is more than the 1 core this process may use; the threads will take turns on it" err.txt \
      || fail "--threads 2 on one core: $(cat err.txt)"
  fi
  # tolerances outside [1e-14, 1e-1]: one line each; at the bounds none
  k run "$rhombic" --rtol 1e-15 --atol 0.5 --t-end 0.01 -o tol.csv
  [ $rc = 0 ] || fail "--rtol 1e-15 --atol 0.5: exit $rc"
  [ "$(wc -l < err.txt)" = 2 ] || fail "tolerances: not two lines: $(cat err.txt)"
  grep -qx "warning: run: --rtol 1e-15 is below 1e-14, outside \\[1e-14, 1e-1\\]: double precision cannot meet it (the steps will shrink or fail)" err.txt \
    || fail "--rtol 1e-15: $(cat err.txt)"
  grep -qx "warning: run: --atol 0.5 is above 1e-1, outside \\[1e-14, 1e-1\\]: the results will have no accurate digit" err.txt \
    || fail "--atol 0.5: $(cat err.txt)"
  complete_csv tol.csv "tolerance warnings"
  k run "$rhombic" --rtol 1e-14 --atol 0.1 --t-end 0.01 -o bounds.csv
  [ $rc = 0 ] && [ ! -s err.txt ] || fail "tolerances at the bounds: $(cat err.txt)"
  ;;
size_limit)
  # an output estimated above 1 GB is refused (nothing created) unless --force; --max-rows caps it
  "$cli" gen chain --n 20 > chain.json
  # (the refused runs under a 100 MB file-size limit and a timeout: a broken limit fails, not fills the disk)
  g() { ( ulimit -f 200000; trap '' XFSZ; exec timeout 20 "$cli" "$@" ) > out.txt 2> err.txt; rc=$?; }
  g run chain.json --dt-out 1e-7 -o big.csv
  one_error "^error: run: the output would be about 24\\.2 GB \\(10000001 rows x 121 columns\\); --max-rows N caps it, a larger --dt-out thins it, --force writes it anyway$" "1e7 rows"
  [ -e big.csv ] && fail "the refused output was created"
  g run chain.json --dt-out 1e-7; one_error "^error: run: the output would be about [0-9.]* GB \\(10000001 rows x 121 columns\\)" "a table of 1e7 rows"
  g run chain.json --dt-out 1e-7 -o - ; one_error "^error: run: the output would be about" "-o - of 1e7 rows"
  # below the limit it runs (1e6 rows of 121 columns: 2.4 GB; of the 19 of chain 3: 0.38 GB)
  "$cli" gen chain --n 3 > chain3.json
  k run chain3.json --dt-out 1e-6 -o small.csv --max-rows 3; [ $rc = 0 ] || fail "chain 3 at 1e-6: $(cat err.txt)"
  # a character device holds nothing: not counted
  k run chain.json --dt-out 1e-7 --t-end 1e-4 -o /dev/null; [ $rc = 0 ] || fail "-o /dev/null: $(cat err.txt)"
  # --max-rows N: the first N rows of the full run, bitwise, and one warning line
  "$cli" run chain.json --t-end 0.5 -o full.csv 2> err.txt || fail "full run"
  k run chain.json --t-end 0.5 -o capped.csv --max-rows 10
  [ $rc = 0 ] || fail "--max-rows 10: exit $rc"
  [ "$(wc -l < capped.csv)" = 11 ] || fail "--max-rows 10: $(wc -l < capped.csv) lines"
  head -11 full.csv | cmp - capped.csv || fail "--max-rows 10 is not the first 10 rows of the full run"
  [ "$(wc -l < err.txt)" = 1 ] && grep -qx "warning: run: --max-rows 10: stopped after 10 rows at t = 0.09 (t_end 0.5)" err.txt \
    || fail "--max-rows 10: $(cat err.txt)"
  k run chain.json --t-end 0.5 -o all.csv --max-rows 51; [ $rc = 0 ] && [ ! -s err.txt ] && cmp all.csv full.csv \
    || fail "--max-rows 51 of 51 rows: $(cat err.txt)"
  # the cap makes a large output acceptable; the table too
  k run chain.json --dt-out 1e-7 -o capped2.csv --max-rows 4; [ $rc = 0 ] && [ "$(wc -l < capped2.csv)" = 5 ] \
    || fail "1e7 rows capped at 4: $(cat err.txt)"
  k run chain.json --dt-out 0.1 --max-rows 3; [ $rc = 0 ] || fail "table --max-rows 3: $(cat err.txt)"
  [ "$(grep -c '^ *0\(\.[12]\)\? ' out.txt)" = 3 ] && [ "$(wc -l < out.txt)" = 5 ] || fail "table --max-rows 3: $(cat out.txt)"
  # --force writes it: started, then stopped by SIGTERM with every row whole
  rm -f forced.csv
  start_run forced.csv 100 chain.json --dt-out 1e-7 -o forced.csv --force
  kill -TERM $pid; wait $pid; rc=$?
  [ $rc = 143 ] || fail "--force run after SIGTERM: exit $rc"
  complete_csv forced.csv "--force"
  ;;
signals)
  # SIGINT / SIGTERM: 130 / 143 after the rows computed so far, for the table
  # too; the last row complete (cli.interrupt covers -o FILE)
  "$cli" gen chain --n 20 > chain.json
  for sig in INT:2 TERM:15; do
    num=${sig#*:}; sig=${sig%:*}
    rm -f table.txt
    "$cli" run chain.json --t-end 1000 --dt-out 0.001 --force > table.txt 2> err.txt &
    pid=$!
    i=0
    while [ "$(cat table.txt 2> /dev/null | wc -l)" -lt 20 ]; do # stdout to a file is block-buffered: 4 KB first
      i=$((i + 1)); [ $i -lt 300 ] || { kill -KILL $pid; fail "SIG$sig: no table after 30 s"; }
      sleep 0.1
    done
    kill -$sig $pid; wait $pid; rc=$?
    [ $rc = $((128 + num)) ] || fail "table: exit $rc after SIG$sig, not $((128 + num))"
    [ "$(wc -l < err.txt)" = 1 ] && grep -qE "^error: interrupted by signal $num at t = [0-9.]+; [0-9]+ rows written$" err.txt \
      || fail "table SIG$sig: $(cat err.txt)"
    rows=$(sed 's/.*; \([0-9]*\) rows written/\1/' err.txt)
    [ "$(wc -l < table.txt)" = $((rows + 1)) ] || fail "table SIG$sig: $rows rows, $(wc -l < table.txt) lines"
    awk 'NF != 19 { exit 1 }' table.txt || fail "table SIG$sig: a partial line: $(tail -1 table.txt)"
    [ "$(tail -c 1 table.txt | od -An -c | tr -d ' ')" = '\n' ] || fail "table SIG$sig: no newline at the end"
  done
  # with progress lines (the timer's cancellations) the signal still stops the run
  rm -f p.csv
  start_run p.csv 50 chain.json --t-end 1000 --dt-out 0.001 --force --progress=0.01 -o p.csv
  kill -INT $pid; wait $pid; rc=$?
  [ $rc = 130 ] || fail "--progress: exit $rc after SIGINT"
  grep -v '^progress: ' err.txt | grep -qE "^error: interrupted by signal 2 at t = [0-9.]+; [0-9]+ rows written$" \
    || fail "--progress SIGINT: $(cat err.txt)"
  [ "$(grep -vc '^progress: ' err.txt)" = 1 ] || fail "--progress SIGINT: other lines: $(cat err.txt)"
  complete_csv p.csv "--progress SIGINT"
  ;;
progress)
  # --progress: periodic lines on stderr (a non-terminal here), also between output
  # rows; the CSV byte for byte that of a run without it
  "$cli" gen ladder --n 100 > ladder.json
  k run ladder.json --t-end 1 --dt-out 1 -o quiet.csv; [ $rc = 0 ] && [ ! -s err.txt ] || fail "no progress by default off a terminal: $(cat err.txt)"
  k run ladder.json --t-end 1 --dt-out 1 -o prog.csv --progress=0.02; [ $rc = 0 ] || fail "--progress: exit $rc"
  cmp quiet.csv prog.csv || fail "--progress changed the CSV"
  n=$(grep -c '^progress: t = [0-9.e+-]* / 1 s ([0-9.]* %), [0-9]* steps, [0-9.]* s elapsed, about [0-9.]* s left$' err.txt)
  [ "$n" -ge 3 ] || fail "--progress=0.02: $n lines in $(cat err.txt)"
  # between the rows at t = 0 and t = 1
  awk '/^progress: t = / { t = $4 + 0; if (t > 0 && t < 1) n++ } END { exit !(n >= 2) }' err.txt \
    || fail "no progress line between the output rows: $(cat err.txt)"
  tail -1 err.txt | grep -q '^progress: t = 1 / 1 s (100.0 %), [0-9]* steps, [0-9.]* s elapsed, done$' || fail "no final line: $(tail -1 err.txt)"
  [ "$(grep -vc '^progress: ' err.txt)" = 0 ] || fail "other lines: $(cat err.txt)"
  # plain --progress: every 2 s (a short run: the final line only); --no-progress / --quiet: none
  k run ladder.json --t-end 0.1 --dt-out 0.1 -o p2.csv --progress
  [ "$(wc -l < err.txt)" = 1 ] && grep -q ', done$' err.txt || fail "--progress on a short run: $(cat err.txt)"
  for off in --no-progress --quiet; do
    k run ladder.json --t-end 0.2 -o off.csv --progress=0.01 $off; [ ! -s err.txt ] || fail "$off: $(cat err.txt)"
  done
  # on a terminal it is on by default (script(1) gives the run a pseudo-terminal)
  if command -v script > /dev/null; then
    script -qec "'$cli' run ladder.json --t-end 0.5 --dt-out 0.5 -o tty.csv" /dev/null > tty.txt 2>&1 < /dev/null
    grep -q "$(printf '\r')  t = .* s left" tty.txt || fail "no progress on a terminal: $(od -c tty.txt | head -5)"
    cmp quiet.csv prog.csv || fail "terminal progress changed the CSV"
    script -qec "'$cli' run ladder.json --t-end 0.5 --dt-out 0.5 -o tty2.csv --no-progress" /dev/null > tty2.txt 2>&1 < /dev/null
    [ -s tty2.txt ] && fail "--no-progress on a terminal: $(od -c tty2.txt | head -3)"
    cmp tty.csv tty2.csv || fail "the terminal's progress changed the CSV"
  fi
  ;;
table_dt_out)
  # without -o the table takes --dt-out; without it about ten times
  k run "$rhombic" --dt-out 0.25; [ $rc = 0 ] || fail "table --dt-out 0.25: $(cat err.txt)"
  [ "$(awk 'NR > 1 && $1 ~ /^[0-9]/ { print $1 }' out.txt | tr '\n' ' ')" = "0 0.25 0.5 0.75 1 " ] \
    || fail "table --dt-out 0.25: $(cat out.txt)"
  k run "$rhombic"; [ "$(grep -c '^ *[0-9][0-9.e-]* ' out.txt)" = 11 ] || fail "table without --dt-out: $(cat out.txt)"
  # the embedded linkage's Table 1: every --dt-out time from 0.05, the paper's columns at its ten times only
  k run --dt-out 0.05; [ $rc = 0 ] || fail "run --dt-out 0.05: $(cat err.txt)"
  [ "$(grep -c '^ *[01]\.[0-9][05] ' out.txt)" = 20 ] || fail "Table 1 at 0.05: $(cat out.txt)"
  [ "$(awk 'NF == 10' out.txt | wc -l)" = 11 ] && [ "$(awk 'NF == 7' out.txt | wc -l)" = 10 ] \
    || fail "Table 1 at 0.05: the paper's columns: $(cat out.txt)"
  k run --dt-out=0.1; cp out.txt a.txt; k run; cmp -s out.txt a.txt || fail "run --dt-out 0.1 is not the default Table 1"
  ;;
gen_scenes)
  # gen:NAME:KEY=V.. builds the scene in memory: the CSV and check byte for byte those of the generated file
  for spec in chain:n=30 tree:depth=4:branching=2 ladder:n=10 fourbars:n=6 rope:n=8 ropeladder:n=3; do
    name=${spec%%:*}
    args=$(echo "${spec#*:}" | sed 's/\([a-z]*\)=/--\1 /g; s/:/ /g')
    "$cli" gen $name $args > $name.json || fail "gen $name $args"
    "$cli" run $name.json --t-end 0.1 --reactions -o file.csv 2> err.txt || fail "run $name.json: $(cat err.txt)"
    "$cli" run gen:$spec --t-end 0.1 --reactions -o mem.csv 2> err.txt || fail "run gen:$spec: $(cat err.txt)"
    cmp file.csv mem.csv || fail "gen:$spec differs from the JSON file"
    "$cli" check $name.json > c1.txt && "$cli" check gen:$spec > c2.txt && cmp c1.txt c2.txt || fail "check gen:$spec"
  done
  "$cli" run gen:chain:n=30 --t-end 0.1 > t1.txt && "$cli" run chain.json --t-end 0.1 > t2.txt && cmp t1.txt t2.txt \
    || fail "the table of gen:chain"
  # mistakes: one line each
  k run gen:chian:n=3;  one_error "^error: gen:chian:n=3: unknown generator 'chian' \\(did you mean 'chain'\\?\\)$" "gen:chian"
  k run gen:grid:n=3;   one_error "^error: gen:grid:n=3: unknown generator 'grid' \\(available: chain, tree, ladder, fourbars, rope, ropeladder\\)$" "gen:grid"
  k run gen:chain:m=3;  one_error "^error: gen:chain:m=3: unknown key 'm' for chain \\(did you mean 'n'\\?\\)$" "gen:chain:m"
  k check gen:tree:dept=3:branching=2; one_error "unknown key 'dept' for tree \\(did you mean 'depth'\\?\\)$" "gen:tree:dept"
  k run gen:chain;      one_error "^error: gen:chain: chain needs n=N \\(e\\.g\\. gen:chain:n=100\\)$" "gen:chain"
  k run gen:tree:depth=3; one_error "^error: gen:tree:depth=3: tree needs branching=N" "gen:tree without branching"
  k run gen:chain:n=0;  one_error "^error: gen:chain:n=0: n must be a whole number from 1 to 1000000, got '0'$" "n=0"
  k run gen:chain:n=2x; one_error "n must be a whole number from 1 to 1000000, got '2x'$" "n=2x"
  k run gen:chain:n;    one_error "^error: gen:chain:n: key 'n' needs a value \\(n=N\\)$" "n without a value"
  k run gen:ropeladder:n=333334; one_error "n must be a whole number from 1 to 333333, got '333334'$" "ropeladder 333334"
  k check gen:tree:depth=30:branching=2; one_error "has more than 1000000 rods$" "a tree too large"
  ;;
write_errors)
  # a full device: non-zero and one line, for run -o, run -o -, the table (also part-way) and check
  nostdout() { # $1 = pattern   then the command after kanesim
    p=$1; shift
    "$cli" "$@" > /dev/full 2> err.txt; rc=$?
    [ $rc != 0 ] || fail "'$*' into /dev/full exited 0"
    [ "$(wc -l < err.txt)" = 1 ] && grep -qE "$p" err.txt || fail "'$*' into /dev/full: $(cat err.txt)"
  }
  full='^error: stdout: write failed: No space left on device'
  nostdout "$full$" check "$rhombic"
  nostdout "$full$" check gen:ladder:n=3
  nostdout "$full$" run "$rhombic"
  nostdout "$full; stopped at t = [0-9.]+, [0-9]+ rows written$" run "$rhombic" --dt-out 0.001
  nostdout "$full(; stopped at t = [0-9.]+, [0-9]+ rows written)?$" run gen:chain:n=3 -o -
  nostdout "$full$" help run
  nostdout "$full$" version
  "$cli" run gen:chain:n=3 -o /dev/full 2> err.txt && fail "run -o /dev/full exited 0"
  [ "$(wc -l < err.txt)" = 1 ] && grep -qx "error: /dev/full: write failed: No space left on device" err.txt \
    || fail "run -o /dev/full: $(cat err.txt)"
  ;;
full_tmpfs)
  # a full file system (a 64 KB tmpfs, mounted as root): non-zero and one line for run -o, the table and check
  [ "$(id -u)" = 0 ] || { echo "full_tmpfs: skipped (needs root to mount a tmpfs)"; exit 77; }
  mkdir -p fs
  mount -t tmpfs -o size=64k tmpfs fs 2> /dev/null || { echo "full_tmpfs: skipped (mount failed)"; exit 77; }
  trap 'umount "$work/fs" 2> /dev/null' EXIT
  dd if=/dev/zero of=fs/filler bs=4k count=100 2> /dev/null # fills it: ENOSPC
  df fs | tail -1
  k run gen:chain:n=3 -o fs/out.csv
  [ $rc = 1 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -qE "^error: fs/out.csv: write failed: No space left on device" err.txt \
    || fail "run -o on a full tmpfs: exit $rc: $(cat err.txt)"
  "$cli" run "$rhombic" > fs/table.txt 2> err.txt; rc=$?
  [ $rc = 1 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -q "^error: stdout: write failed: No space left on device" err.txt \
    || fail "the table on a full tmpfs: exit $rc: $(cat err.txt)"
  "$cli" check gen:ladder:n=3 > fs/check.txt 2> err.txt; rc=$?
  [ $rc = 1 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -q "^error: stdout: write failed: No space left on device" err.txt \
    || fail "check on a full tmpfs: exit $rc: $(cat err.txt)"
  ;;
*) echo "unknown case $case" >&2; exit 2 ;;
esac
echo "$case: ok"

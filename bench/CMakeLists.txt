# bench/: the linear-solver benchmark (configure with -DDATI_BUILD_BENCH=ON, or the
# `bench` preset). One executable, solver_bench: run without --child it is the driver that starts one
# child process (itself, exec'ed with --child ...) per (n, solver, right-hand sides) configuration,
# reads each child's figures from a pipe and its peak RSS from wait4(), and prints a markdown table.
# bench/run_solver_bench.sh builds it with the preset and runs the whole table.
add_executable(solver_bench solver_bench.cpp bench_child.cpp lapack_band.cpp process.cpp)
target_link_libraries(solver_bench PRIVATE dati_solver dati_model LAPACK::LAPACK dati_warnings)

# The long-track benchmark (docs/performance.md, "Long tracks"): one dynamic run
# per process on the embedded default input with a track of --length-km, one JSON line on stdout;
# bench/run_long_track_bench.sh runs the table.
add_executable(long_track_bench long_track_bench.cpp long_track_options.cpp long_track_case.cpp long_track_compare.cpp)
target_link_libraries(long_track_bench PRIVATE dati_io dati_solver dati_model dati_warnings)

# The machine's floor (docs/performance.md): read and read+write bandwidth from L1 to DRAM, multiply-add
# latency and throughput (scalar, SSE2, gather-indexed), best and median; standard library only.
# bench/machine_floor.sh builds and runs it pinned to one core.
add_executable(machine_floor machine_floor.cpp)
target_link_libraries(machine_floor PRIVATE dati_warnings)

# What one time step must touch and compute, and its floor on a given machine (docs/performance.md,
# "The time step at the machine's limit"); bench/step_against_floor.sh runs it with machine_floor's
# figures.
add_executable(step_floor step_floor.cpp)
target_link_libraries(step_floor PRIVATE dati_io dati_solver dati_model dati_warnings)

# The step's two kernels on the track, timed alone: the one-column solve and the advance pass.
add_executable(step_kernels step_kernels.cpp)
target_link_libraries(step_kernels PRIVATE dati_io dati_solver dati_model dati_warnings)

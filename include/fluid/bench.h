/*
 * bench.h - `fluid bench`: SPH throughput on a dam-break block at rest
 * spacing, per phase.
 */
#ifndef FLUID_BENCH_H
#define FLUID_BENCH_H

/* argv[0] is "bench"; returns the exit status. */
int bench_main(int argc, char **argv);

#endif

/*
 * MPI for limber mc (docs/montecarlo.md, "MPI"): the only file that calls MPI. Built with
 * LIMBER_MPI (CMake finds OpenMPI); without it, or when limber was not launched by mpirun,
 * every function here is the one-process answer and MPI is never initialized, so the same
 * binary runs its threads as always without mpirun.
 *
 * The protocol is small. Rank 0 hands out blocks of run positions on request (its main thread
 * serves, polling with sleeps that grow from 0.1 to 5 ms, so that it does not spin a core its
 * own workers need);
 * a rank asks for its next block while half of the current one is left (tools/mc_orch.c), and
 * a block of 0 runs tells it the campaign is done. At the end every rank sends rank 0 its results as one
 * message of bytes (tools/mc_orch.c packs them): the ranks run the same binary, so the bytes
 * mean the same to both sides.
 */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tools/mc.h"

#ifdef LIMBER_MPI
#include <mpi.h>

enum { TAG_ASK = 1, TAG_GRANT = 2, TAG_RESULT = 3, TAG_RESULT_SIZE = 4 };
enum { ASK_BLOCK = 0, ASK_LEAVE = 1 };

/* Launched by mpirun (OpenMPI), srun or another PMI launcher. */
static int launched(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"};
    for (size_t k = 0; k < sizeof vars / sizeof vars[0]; k++) {
        if (getenv(vars[k])) {
            return 1;
        }
    }
    return 0;
}

/* Sleep us microseconds. */
static void nap(long us)
{
    struct timespec ts = {us / 1000000, (us % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

/* Wait for a message from `from` with `tag` without spinning a core: polls 0.1 ms apart at
 * first, then twice as far apart each time up to 5 ms (a request waits at most that long; an
 * idle rank 0 wakes 200 times a second, not 10000). */
static void wait_for(int from, int tag, MPI_Status *st)
{
    int flag = 0;
    long us = 100;
    for (;;) {
        MPI_Iprobe(from, tag, MPI_COMM_WORLD, &flag, st);
        if (flag) {
            return;
        }
        nap(us);
        us = us < 5000 ? 2 * us : 5000;
    }
}

int mc_mpi_start(mc_mpi *m)
{
    int provided = 0;
    memset(m, 0, sizeof *m);
    m->size = 1;
    if (!launched()) {
        return 0;
    }
    /* Only the main thread of a rank calls MPI; the workers are threads of their own. */
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "limber mc: MPI_Init_thread failed\n");
        return -1;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &m->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &m->size);
    m->on = 1;
    return 0;
}

void mc_mpi_end(mc_mpi *m)
{
    if (m->on) {
        MPI_Finalize();
        m->on = 0;
    }
}

int mc_mpi_max(const mc_mpi *m, int v)
{
    int out = v;
    if (m->on) {
        MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    }
    return out;
}

int mc_mpi_bcast(const mc_mpi *m, int v)
{
    if (m->on) {
        MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    }
    return v;
}

void mc_mpi_serve(const mc_mpi *m, long (*grant)(void *user, long *start), void *user)
{
    int left = m->size - 1;
    while (left > 0) {
        MPI_Status st;
        int what = 0;
        long block[2] = {0, 0};
        wait_for(MPI_ANY_SOURCE, TAG_ASK, &st);
        MPI_Recv(&what, 1, MPI_INT, st.MPI_SOURCE, TAG_ASK, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (what == ASK_LEAVE) {
            left--;
            continue;
        }
        block[1] = grant(user, &block[0]);
        MPI_Send(block, 2, MPI_LONG, st.MPI_SOURCE, TAG_GRANT, MPI_COMM_WORLD);
        left -= block[1] == 0;
    }
}

long mc_mpi_ask(const mc_mpi *m, long *start)
{
    int what = ASK_BLOCK;
    long block[2] = {0, 0};
    MPI_Status st;
    (void)m;
    MPI_Send(&what, 1, MPI_INT, 0, TAG_ASK, MPI_COMM_WORLD);
    wait_for(0, TAG_GRANT, &st);
    MPI_Recv(block, 2, MPI_LONG, 0, TAG_GRANT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    *start = block[0];
    return block[1];
}

void mc_mpi_leave(const mc_mpi *m)
{
    int what = ASK_LEAVE;
    (void)m;
    MPI_Send(&what, 1, MPI_INT, 0, TAG_ASK, MPI_COMM_WORLD);
}

int mc_mpi_send(const mc_mpi *m, const void *buf, size_t n)
{
    unsigned long long size = n;
    (void)m;
    if (n > (size_t)0x7fffffff) {
        return -1; /* one message of at most 2 GiB: MPI counts are ints */
    }
    MPI_Send(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, TAG_RESULT_SIZE, MPI_COMM_WORLD);
    MPI_Send(buf, (int)n, MPI_BYTE, 0, TAG_RESULT, MPI_COMM_WORLD);
    return 0;
}

void *mc_mpi_recv(const mc_mpi *m, int from, size_t *n)
{
    unsigned long long size = 0;
    MPI_Status st;
    void *buf;
    (void)m;
    wait_for(from, TAG_RESULT_SIZE, &st);
    MPI_Recv(&size, 1, MPI_UNSIGNED_LONG_LONG, from, TAG_RESULT_SIZE, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    buf = malloc(size ? size : 1);
    if (!buf) {
        /* The sender waits in MPI_Send for this message: end every rank rather than hang. */
        fprintf(stderr, "limber mc: out of memory for the results of rank %d\n", from);
        MPI_Abort(MPI_COMM_WORLD, 1);
        return NULL;
    }
    wait_for(from, TAG_RESULT, &st);
    MPI_Recv(buf, (int)size, MPI_BYTE, from, TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    *n = (size_t)size;
    return buf;
}

#else /* no MPI in this build: one process, always */

int mc_mpi_start(mc_mpi *m)
{
    memset(m, 0, sizeof *m);
    m->size = 1;
    return 0;
}

void mc_mpi_end(mc_mpi *m)
{
    (void)m;
}

int mc_mpi_max(const mc_mpi *m, int v)
{
    (void)m;
    return v;
}

int mc_mpi_bcast(const mc_mpi *m, int v)
{
    (void)m;
    return v;
}

void mc_mpi_serve(const mc_mpi *m, long (*grant)(void *user, long *start), void *user)
{
    (void)m;
    (void)grant;
    (void)user;
}

long mc_mpi_ask(const mc_mpi *m, long *start)
{
    (void)m;
    *start = 0;
    return 0;
}

void mc_mpi_leave(const mc_mpi *m)
{
    (void)m;
}

int mc_mpi_send(const mc_mpi *m, const void *buf, size_t n)
{
    (void)m;
    (void)buf;
    (void)n;
    return -1;
}

void *mc_mpi_recv(const mc_mpi *m, int from, size_t *n)
{
    (void)m;
    (void)from;
    *n = 0;
    return NULL;
}

#endif

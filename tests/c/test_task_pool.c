/* SPDX-License-Identifier: GPL-2.0-or-later
 * The task pool (task_pool.h): every task runs exactly once for any thread
 * count, the caller's thread works as thread 0 or only waits, a cancel
 * stops the taking of tasks, the waiting caller polls, and the started
 * threads are niced while the caller is not. */
#include <errno.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#endif

#include "ctest.h"
#include "task_pool.h"

#define MAX_TASKS 1000
#define MAX_THREADS 8

typedef struct Counts {
  _Atomic int runs[MAX_TASKS];    /* times each task ran */
  _Atomic int by_thread[MAX_THREADS]; /* tasks each thread ran */
  _Atomic int bad_thread;         /* a thread index out of range */
  _Atomic int ran;                /* tasks run in all */
  int cancel_after;               /* a task cancels the run once this many ran (0: none) */
  TaskPool *pool;
  int polls;                      /* poll calls */
  int poll_cancels_at;            /* the poll cancels at this call (0: never) */
  _Atomic int nice_seen[MAX_THREADS]; /* thread's nice + 100 (0: not seen) */
  int sleep_us;                   /* each task sleeps this long */
} Counts;

static int thread_nice(void)
{
#ifdef __linux__
  errno = 0;
  const int n = getpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid));
  return errno == 0 ? n : -1000;
#else
  return 0;
#endif
}

static void count_task(void *user, int thread, int task)
{
  Counts *c = user;
  if (thread < 0 || thread >= MAX_THREADS) {
    atomic_fetch_add(&c->bad_thread, 1);
    return;
  }
  atomic_fetch_add(&c->runs[task], 1);
  atomic_fetch_add(&c->by_thread[thread], 1);
  atomic_store(&c->nice_seen[thread], thread_nice() + 100);
  if (c->sleep_us) {
    const struct timespec ts = {0, c->sleep_us * 1000L};
    nanosleep(&ts, NULL);
  }
  const int ran = atomic_fetch_add(&c->ran, 1) + 1;
  if (c->cancel_after && ran >= c->cancel_after) task_pool_cancel(c->pool);
}

static int count_poll(void *user)
{
  Counts *c = user;
  c->polls++;
  return c->poll_cancels_at && c->polls >= c->poll_cancels_at;
}

/* Every task once, for thread counts 1..MAX_THREADS, working caller or not. */
static void test_all_once(void)
{
  static Counts c;
  for (int caller_works = 0; caller_works <= 1; caller_works++) {
    for (int threads = 1; threads <= MAX_THREADS; threads++) {
      const int tasks = 1 + 97 * threads; /* not a multiple of the threads */
      memset(&c, 0, sizeof(c));
      TaskPool pool = task_pool_init(tasks, threads, count_task, &c);
      pool.caller_works = caller_works;
      pool.poll_seconds = 0.01;
      const int started = task_pool_run(&pool);
      CHECK(started == (caller_works ? threads - 1 : threads), "started %d of %d", started,
            threads);
      int once = 1;
      for (int i = 0; i < tasks; i++) once &= atomic_load(&c.runs[i]) == 1;
      CHECK(once, "every task once (%d threads, caller works %d)", threads, caller_works);
      CHECK(atomic_load(&c.ran) == tasks, "ran %d of %d", atomic_load(&c.ran), tasks);
      CHECK(atomic_load(&c.bad_thread) == 0, "thread index in range");
      int sum = 0;
      for (int t = threads; t < MAX_THREADS; t++) sum += atomic_load(&c.by_thread[t]);
      CHECK(sum == 0, "no thread index beyond %d", threads - 1);
    }
  }
  /* more threads than tasks: one thread per task at most */
  memset(&c, 0, sizeof(c));
  TaskPool pool = task_pool_init(3, MAX_THREADS, count_task, &c);
  CHECK(task_pool_run(&pool) == 3, "threads capped to the tasks");
  CHECK(atomic_load(&c.ran) == 3, "three tasks");
  /* no task: nothing runs, nothing hangs */
  memset(&c, 0, sizeof(c));
  pool = task_pool_init(0, 4, count_task, &c);
  pool.caller_works = 1;
  task_pool_run(&pool);
  CHECK(atomic_load(&c.ran) == 0, "no task ran");
}

/* The working caller is thread 0 and, alone, runs everything in order. */
static void test_caller_alone(void)
{
  static Counts c;
  memset(&c, 0, sizeof(c));
  TaskPool pool = task_pool_init(50, 1, count_task, &c);
  pool.caller_works = 1;
  pool.poll = count_poll;
  CHECK(task_pool_run(&pool) == 0, "no thread started");
  CHECK(atomic_load(&c.by_thread[0]) == 50, "thread 0 ran all: %d",
        atomic_load(&c.by_thread[0]));
  CHECK(c.polls == 50, "polled after each of its tasks: %d", c.polls);
}

/* A task's cancel or a poll's stops the taking of tasks. */
static void test_cancel(void)
{
  static Counts c;
  memset(&c, 0, sizeof(c));
  TaskPool pool = task_pool_init(MAX_TASKS, 4, count_task, &c);
  c.pool = &pool;
  c.cancel_after = 10;
  c.sleep_us = 200;
  task_pool_run(&pool);
  const int ran = atomic_load(&c.ran);
  CHECK(ran >= 10 && ran < 10 + 4, "cancel from a task: %d ran", ran);
  CHECK(pool.cancel, "the run reads as cancelled");

  memset(&c, 0, sizeof(c));
  pool = task_pool_init(MAX_TASKS, 2, count_task, &c);
  c.sleep_us = 2000;
  pool.poll = count_poll;
  pool.poll_seconds = 0.001;
  c.poll_cancels_at = 3;
  task_pool_run(&pool);
  CHECK(c.polls == 3, "the waiting caller polled until it cancelled: %d", c.polls);
  CHECK(atomic_load(&c.ran) < MAX_TASKS / 2, "poll cancel stopped the run: %d ran",
        atomic_load(&c.ran));
}

/* The started threads run pool.nice nicer; the caller's thread is left. */
static void test_nice(void)
{
#ifdef __linux__
  static Counts c;
  const int before = thread_nice();
  memset(&c, 0, sizeof(c));
  TaskPool pool = task_pool_init(64, 3, count_task, &c);
  pool.caller_works = 1;
  pool.nice = 5;
  c.sleep_us = 500;
  CHECK(task_pool_run(&pool) == 2, "two started");
  CHECK(thread_nice() == before, "caller's nice unchanged: %d -> %d", before, thread_nice());
  if (atomic_load(&c.nice_seen[0]))
    CHECK(atomic_load(&c.nice_seen[0]) - 100 == before, "caller ran its tasks un-niced");
  for (int t = 1; t < 3; t++) {
    const int seen = atomic_load(&c.nice_seen[t]);
    if (seen == 0) continue; /* the thread got no task */
    const int want = before + 5 > 19 ? 19 : before + 5;
    CHECK(seen - 100 == want, "thread %d nice %d, want %d", t, seen - 100, want);
  }
  int any = 0;
  for (int t = 1; t < 3; t++) any |= atomic_load(&c.nice_seen[t]) != 0;
  CHECK(any, "a started thread ran a task");
#endif
}

int main(void)
{
  CHECK(task_pool_threads(3) == 3, "requested threads kept");
  CHECK(task_pool_threads(0) >= 1, "0: the cores, at least one");
  test_all_once();
  test_caller_alone();
  test_cancel();
  test_nice();
  return ctest_finish();
}

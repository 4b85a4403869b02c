/* SPDX-License-Identifier: GPL-2.0-or-later
 * The render's one task pool: tasks 0..n-1 (tile bands, light-cache rows,
 * empty-grid layers) run over a few threads that take the next task from a
 * shared counter, until all are taken or the run is cancelled.
 *
 * A run is one call of task_pool_run: its threads are started for it and
 * joined before it returns, so no thread outlives the stage that asked for
 * it and nothing is global.  Which thread runs which task depends on timing:
 * a task must write only its own results (or per-thread ones, indexed by the
 * thread argument), so the output does not depend on the thread count. */
#ifndef TASK_POOL_H
#define TASK_POOL_H

#include <pthread.h>

/* Run task `task` on thread `thread` (0..threads-1; 0 is the caller's thread
 * when it works). */
typedef void (*TaskFn)(void *user, int thread, int task);

/* Asked on the caller's thread (see TaskPool.caller_works): returns nonzero
 * to cancel the run. */
typedef int (*TaskPollFn)(void *user);

typedef struct TaskPool {
  /* set by the caller before task_pool_run */
  int tasks;        /* tasks 0..tasks-1 */
  int threads;      /* threads to run them on, >= 1 (fewer when there are fewer tasks) */
  int nice;         /* started threads run this much nicer than the caller (Linux); 0: as it */
  int caller_works; /* the caller's thread is thread 0 and runs tasks too, asking poll after
                     * each; else it only waits, asking poll every poll_seconds and
                     * whenever a task ends */
  double poll_seconds; /* the waiting caller's poll interval (caller_works == 0) */
  TaskFn run;
  TaskPollFn poll;  /* NULL: nothing to ask */
  void *user;
  /* set by the run: read by tasks to stop early (as ShadeInput.cancel), and
   * written by task_pool_cancel and a poll that returns nonzero */
  volatile int cancel;
  /* the run's state (task_pool.c) */
  int next;     /* next task to take */
  int finished; /* tasks that returned (counted for a waiting caller only) */
  int running;  /* started threads still taking tasks */
  pthread_mutex_t lock; /* guards next, finished, running */
  pthread_cond_t cond;  /* a task returned or a thread stopped (wakes the waiting caller) */
} TaskPool;

/* A TaskPool for `tasks` tasks of `run` on `threads` threads, other fields 0. */
TaskPool task_pool_init(int tasks, int threads, TaskFn run, void *user);

/* Run pool->run over every task on pool->threads threads (threads
 * 1..threads-1 started, thread 0 the caller's when caller_works; all
 * started when not), until every task has been taken and has returned or
 * the run is cancelled: a cancelled run takes no further task, and waits for
 * the ones running to return.  The started threads are made pool->nice
 * steps nicer.  Returns the number of threads started: a thread that cannot
 * be started is left out, its tasks run by the others (with caller_works the
 * caller alone runs them all; without, 0 means no task ran). */
int task_pool_run(TaskPool *pool);

/* Ask the run to stop (from a task or a poll): every thread takes no
 * further task.  Thread-safe. */
void task_pool_cancel(TaskPool *pool);

/* Threads for a render setting of `requested` (0: one per online core). */
int task_pool_threads(int requested);

#endif

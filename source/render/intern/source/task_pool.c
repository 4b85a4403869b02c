/* SPDX-License-Identifier: GPL-2.0-or-later
 * The task pool (see task_pool.h): a shared counter under a lock, threads
 * started per run, the caller's thread working or waiting on a condition
 * with a timeout to poll. */
#include <errno.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#endif

#include "task_pool.h"

TaskPool task_pool_init(int tasks, int threads, TaskFn run, void *user)
{
  TaskPool p = {0};
  p.tasks = tasks;
  p.threads = threads;
  p.run = run;
  p.user = user;
  return p;
}

int task_pool_threads(int requested)
{
  if (requested > 0) return requested;
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

void task_pool_cancel(TaskPool *pool) { pool->cancel = 1; }

/* Make the calling thread `nice` steps nicer (a lower priority): Linux
 * keeps a nice value per thread, so this leaves the caller's thread and the
 * rest of the process as they were.  Elsewhere, or if refused, nothing. */
static void lower_thread_priority(int nice)
{
#ifdef __linux__
  if (nice <= 0) return;
  const id_t tid = (id_t)syscall(SYS_gettid);
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno == 0) setpriority(PRIO_PROCESS, tid, now + nice);
#else
  (void)nice;
#endif
}

/* The next task to run, or -1 when none is left or the run is cancelled. */
static int take_task(TaskPool *p)
{
  pthread_mutex_lock(&p->lock);
  const int i = (p->cancel || p->next >= p->tasks) ? -1 : p->next++;
  pthread_mutex_unlock(&p->lock);
  return i;
}

/* A task has returned: counted, and the waiting caller woken. */
static void task_returned(TaskPool *p)
{
  pthread_mutex_lock(&p->lock);
  p->finished++;
  pthread_cond_signal(&p->cond);
  pthread_mutex_unlock(&p->lock);
}

/* Thread `thread` takes tasks until none is left; the caller's (polls)
 * asks pool->poll after each.  Only a waiting caller needs to hear of each
 * task's end: a working one joins the threads (a light-cache row takes well
 * under a millisecond: no second lock per row for nothing). */
static void run_tasks(TaskPool *p, int thread, int polls)
{
  for (int i; (i = take_task(p)) >= 0;) {
    p->run(p->user, thread, i);
    if (!p->caller_works) task_returned(p);
    if (polls && p->poll(p->user)) task_pool_cancel(p);
  }
}

typedef struct PoolThread {
  TaskPool *pool;
  int thread;
  pthread_t tid;
} PoolThread;

static void *pool_thread(void *arg)
{
  PoolThread *t = arg;
  TaskPool *p = t->pool;
  lower_thread_priority(p->nice);
  run_tasks(p, t->thread, 0);
  pthread_mutex_lock(&p->lock);
  p->running--;
  pthread_cond_signal(&p->cond);
  pthread_mutex_unlock(&p->lock);
  return NULL;
}

/* The caller's thread while the others work: poll, then sleep until a task
 * returns or poll_seconds pass, until every task has returned, the run is
 * cancelled or no started thread is left. */
static void wait_polling(TaskPool *p)
{
  for (;;) {
    if (p->poll && p->poll(p->user)) task_pool_cancel(p);
    pthread_mutex_lock(&p->lock);
    const int done = p->finished >= p->tasks || p->cancel || p->running == 0;
    if (!done) {
      struct timespec ts;
      clock_gettime(CLOCK_REALTIME, &ts);
      ts.tv_nsec += (long)(p->poll_seconds * 1e9);
      ts.tv_sec += ts.tv_nsec / 1000000000L;
      ts.tv_nsec %= 1000000000L;
      pthread_cond_timedwait(&p->cond, &p->lock, &ts);
    }
    pthread_mutex_unlock(&p->lock);
    if (done) break;
  }
}

int task_pool_run(TaskPool *p)
{
  int threads = p->threads < p->tasks ? p->threads : p->tasks;
  if (threads < 1) threads = 1;
  const int first = p->caller_works ? 1 : 0; /* the first thread to start */
  PoolThread *pt = threads > first ? malloc(sizeof(PoolThread) * (size_t)threads) : NULL;
  p->cancel = 0;
  p->next = p->finished = p->running = 0;
  pthread_mutex_init(&p->lock, NULL);
  pthread_cond_init(&p->cond, NULL);
  int started = 0;
  for (int t = first; pt && t < threads; t++) {
    pt[started].pool = p;
    pt[started].thread = first + started;
    pthread_mutex_lock(&p->lock);
    p->running++; /* before it starts: it may stop at once */
    pthread_mutex_unlock(&p->lock);
    if (pthread_create(&pt[started].tid, NULL, pool_thread, &pt[started]) != 0) {
      pthread_mutex_lock(&p->lock);
      p->running--;
      pthread_mutex_unlock(&p->lock);
      break;
    }
    started++;
  }
  if (p->caller_works) run_tasks(p, 0, p->poll != NULL);
  else if (started > 0) wait_polling(p);
  for (int t = 0; t < started; t++) pthread_join(pt[t].tid, NULL);
  pthread_mutex_destroy(&p->lock);
  pthread_cond_destroy(&p->cond);
  free(pt);
  return started;
}

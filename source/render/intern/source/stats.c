/* SPDX-License-Identifier: GPL-2.0-or-later
 * The render counters by name (RE_render.h RE_STATS_COUNTERS): the table
 * the add-on and the tools read instead of a hand-written copy. */
#include <stddef.h>

#include "RE_render.h"

typedef struct StatsCounter {
  const char *name;
  const char *doc;
  size_t offset; /* of its field in RE_Stats */
} StatsCounter;

#define STATS_ROW(name, merge, doc) {#name, doc, offsetof(RE_Stats, name)},
static const StatsCounter stats_counters[] = {RE_STATS_COUNTERS(STATS_ROW)};
#undef STATS_ROW
enum { STATS_COUNT = (int)(sizeof(stats_counters) / sizeof(stats_counters[0])) };

/* the counters are the struct's tail, contiguous, in the table's order: a
 * ctypes or numpy mirror built from the names has RE_Stats's layout */
#define STATS_ONE(name, merge, doc) +1
_Static_assert(sizeof(RE_Stats) == offsetof(RE_Stats, camera_samples) +
                                       sizeof(uint64_t) * (0 RE_STATS_COUNTERS(STATS_ONE)),
               "RE_Stats: the counters follow the times, threads and tiles, nothing after");
#undef STATS_ONE

int RE_stats_count(void) { return STATS_COUNT; }

const char *RE_stats_name(int index)
{
  return index >= 0 && index < STATS_COUNT ? stats_counters[index].name : NULL;
}

const char *RE_stats_doc(int index)
{
  return index >= 0 && index < STATS_COUNT ? stats_counters[index].doc : NULL;
}

uint64_t RE_stats_value(const RE_Stats *stats, int index)
{
  if (!stats || index < 0 || index >= STATS_COUNT) return 0;
  const uint64_t *v = (const uint64_t *)((const char *)stats + stats_counters[index].offset);
  return *v;
}

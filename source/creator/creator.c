/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds: render a BI Clouds scene file without Blender, in the manner of
 * Blender's command line:
 *   biclouds -b scene.json -o out/frame_ -f 1 [-t threads] [-F EXR|EXR_HALF|PNG|PNG16]
 * Exit status: 0 rendered, 1 failed (I/O, memory), 2 bad input (the scene or
 * the command line), 128 + signal number when SIGINT or SIGTERM stopped it
 * (docs/cli.md lists what is left on disk in each case). */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "RE_imageio.h"
#include "RE_render.h"
#include "RE_scene.h"
#include "RE_scenefile.h"

#define EXIT_FAILED 1
#define EXIT_BAD_INPUT 2
/* A shell's status for a process a signal stopped: 128 + its number. */
#define EXIT_SIGNAL_BASE 128

/* The signal (SIGINT, SIGTERM) that asked to stop, 0 while none did. */
static volatile sig_atomic_t stop_signal = 0;
/* Set while the image is written: the temporary the handler removes. */
static char writing_tmp[4096];
static volatile sig_atomic_t writing = 0;

/* SIGINT / SIGTERM: while rendering, a request to stop polled by the cancel
 * callback; while writing, the temporary file is removed (unlink is
 * async-signal-safe) and the process ends by the signal at once, leaving no
 * file; a second signal ends it at once too. */
static void on_signal(int sig)
{
  if (writing || stop_signal) {
    if (writing) unlink(writing_tmp);
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  stop_signal = sig;
}

static int on_cancel(void *user)
{
  (void)user;
  return stop_signal != 0;
}

static const char *signal_name(int sig) { return sig == SIGTERM ? "SIGTERM" : "SIGINT"; }

static void usage(FILE *f)
{
  fprintf(f,
          "usage: biclouds -b SCENE.json [-o OUTPUT] [-f FRAME] [-t THREADS] [-F FORMAT] [-q]\n"
          "                [--write-scene FILE.json]\n"
          "  -b SCENE     scene file to render (JSON, see docs/scene_format.md)\n"
          "  -o OUTPUT    output path; '#' characters are replaced by the zero-padded frame\n"
          "               number, otherwise the frame number (4 digits) and extension are\n"
          "               appended, as Blender does (default: //render_ -> ./render_0001.exr)\n"
          "  -f FRAME     frame number to render (sets settings.frame)\n"
          "  -t THREADS   worker threads (0: all cores)\n"
          "  -F FORMAT    EXR (float, default), EXR_HALF, PNG (8 bit), PNG16\n"
          "  --format F   the same, lower case accepted: exr, exr-half, png, png16\n"
          "  -q           no progress bar\n"
          "  --write-scene FILE  write the scene as read (all fields) and exit\n"
          "  -v, --version\n");
}

typedef struct Progress {
  int tty;
  int last;
} Progress;

static void on_progress(void *user, float f)
{
  Progress *p = user;
  const int permille = (int)(f * 1000.0f + 0.5f); /* a slow frame's bar moves by 0.1 % */
  if (!p->tty || permille == p->last) return;
  p->last = permille;
  const int width = 40, fill = permille * width / 1000;
  char bar[64];
  for (int i = 0; i < width; i++) bar[i] = i < fill ? '#' : '.';
  bar[width] = '\0';
  fprintf(stderr, "\r[%s] %5.1f%%", bar, permille / 10.0);
  fflush(stderr);
}

static int parse_format(const char *s, RE_ImageFormat *r_fmt, const char **r_ext)
{
  static const struct { const char *a, *b, *ext; RE_ImageFormat fmt; } table[] = {
      {"EXR", "exr", ".exr", RE_IMAGE_EXR_FLOAT}, {"EXR_HALF", "exr-half", ".exr", RE_IMAGE_EXR_HALF},
      {"PNG", "png", ".png", RE_IMAGE_PNG8}, {"PNG16", "png16", ".png", RE_IMAGE_PNG16}};
  for (size_t i = 0; i < sizeof(table) / sizeof(table[0]); i++) {
    if (!strcmp(s, table[i].a) || !strcmp(s, table[i].b)) {
      *r_fmt = table[i].fmt;
      *r_ext = table[i].ext;
      return 1;
    }
  }
  return 0;
}

/* Blender's output naming: "//" is the current folder; '#'s become the
 * zero-padded frame; without '#', 4 digits and the extension are appended. */
static void output_path(const char *pattern, int frame, const char *ext, char *out, size_t len)
{
  if (!strncmp(pattern, "//", 2)) pattern += 2;
  const char *hash = strchr(pattern, '#');
  if (!hash) {
    snprintf(out, len, "%s%04d%s", pattern, frame, ext);
    return;
  }
  int n = 0;
  while (hash[n] == '#') n++;
  snprintf(out, len, "%.*s%0*d%s", (int)(hash - pattern), pattern, n, frame, hash + n);
}

static int parse_int(const char *s, const char *flag, int *r_v)
{
  char *end;
  errno = 0;
  const long v = strtol(s, &end, 10);
  if (errno || *end || end == s || v < -1048574 || v > 1048574) {
    fprintf(stderr, "biclouds: %s needs an integer, got '%s'\n", flag, s);
    return 0;
  }
  *r_v = (int)v;
  return 1;
}

/* Set a settings field from the command line, or say why not (the library's
 * message names the field and its range). */
static int set_setting(RE_Scene *scene, const char *flag, const char *field, double v)
{
  if (RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, field, v) == RE_OK) return 1;
  fprintf(stderr, "biclouds: error: %s %g: %s\n", flag, v, RE_scene_error(scene));
  return 0;
}

static void print_new_warnings(const RE_Scene *scene, int *r_printed)
{
  for (; *r_printed < RE_scene_warning_count(scene); ++*r_printed)
    fprintf(stderr, "biclouds: warning: %s\n", RE_scene_warning(scene, *r_printed));
}

/* Stopped by a signal before anything was written: said, then the process
 * ends by that signal (its default action), as the caller expects of
 * SIGINT / SIGTERM (a shell's status 128 + the signal's number). */
static int stopped(const char *when)
{
  const int sig = stop_signal;
  fprintf(stderr, "biclouds: %s %s: nothing written\n", signal_name(sig), when);
  fflush(stderr);
  signal(sig, SIG_DFL);
  raise(sig);
  return EXIT_SIGNAL_BASE + sig; /* not reached */
}

int main(int argc, char **argv)
{
  const char *scene_path = NULL, *out_pattern = "//render_", *write_scene = NULL;
  int frame = 0, have_frame = 0, threads = -1, quiet = 0;
  RE_ImageFormat fmt = RE_IMAGE_EXR_FLOAT;
  const char *ext = ".exr";
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const int more = i + 1 < argc;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      usage(stdout);
      return 0;
    }
    else if (!strcmp(a, "-v") || !strcmp(a, "--version")) {
      printf("biclouds %s\n", RE_version());
      return 0;
    }
    else if (!strcmp(a, "-q")) quiet = 1;
    else if (!strcmp(a, "-b") && more) scene_path = argv[++i];
    else if (!strcmp(a, "-o") && more) out_pattern = argv[++i];
    else if (!strcmp(a, "--write-scene") && more) write_scene = argv[++i];
    else if (!strcmp(a, "-f") && more) {
      if (!parse_int(argv[++i], "-f", &frame)) return EXIT_BAD_INPUT;
      have_frame = 1;
    }
    else if (!strcmp(a, "-t") && more) {
      if (!parse_int(argv[++i], "-t", &threads) || threads < 0) {
        fprintf(stderr, "biclouds: -t needs a thread count >= 0\n");
        return EXIT_BAD_INPUT;
      }
    }
    else if ((!strcmp(a, "-F") || !strcmp(a, "--format")) && more) {
      if (!parse_format(argv[++i], &fmt, &ext)) {
        fprintf(stderr, "biclouds: unknown format '%s' (EXR, EXR_HALF, PNG, PNG16)\n", argv[i]);
        return EXIT_BAD_INPUT;
      }
    }
    else {
      fprintf(stderr, "biclouds: unknown or incomplete argument '%s'\n", a);
      usage(stderr);
      return EXIT_BAD_INPUT;
    }
  }
  if (!scene_path) {
    usage(stderr);
    return EXIT_BAD_INPUT;
  }
  struct sigaction sa;
  memset(&sa, 0, sizeof(sa));
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  char err[2048];
  RE_Scene *scene = NULL;
  RE_StatusCode st = RE_scenefile_read(scene_path, &scene, err, sizeof(err));
  if (st != RE_OK) {
    fprintf(stderr, "biclouds: error: %s: %s\n", scene_path, err);
    return st == RE_ERROR_NOMEM ? EXIT_FAILED : EXIT_BAD_INPUT;
  }
  if (have_frame) {
    if (!set_setting(scene, "-f", "frame", frame)) {
      RE_scene_free(scene);
      return EXIT_BAD_INPUT;
    }
  }
  else {
    double f;
    RE_scene_get_float(scene, RE_DATA_SETTINGS, 0, "frame", &f);
    frame = (int)f;
  }
  if (threads >= 0 && !set_setting(scene, "-t", "threads", threads)) {
    RE_scene_free(scene);
    return EXIT_BAD_INPUT;
  }
  if (write_scene) {
    st = RE_scenefile_write(scene, write_scene, err, sizeof(err));
    if (st != RE_OK) fprintf(stderr, "biclouds: error: %s\n", err);
    RE_scene_free(scene);
    return st == RE_OK ? 0 : EXIT_FAILED;
  }

  /* the output is checked before the work: a render is never lost to a
   * missing or read-only folder */
  char path[4096];
  output_path(out_pattern, frame, ext, path, sizeof(path));
  const int stale = RE_image_remove_stale_temps(path);
  if (stale > 0)
    fprintf(stderr, "biclouds: removed %d temporary file(s) of '%s' left by an interrupted run\n",
            stale, path);
  if (RE_image_check_output(path, err, sizeof(err)) != RE_OK ||
      !RE_image_temp_path(path, writing_tmp, sizeof(writing_tmp))) {
    fprintf(stderr, "biclouds: error: %s\n", err);
    RE_scene_free(scene);
    return EXIT_FAILED;
  }

  Progress prog = {!quiet && isatty(2), -1};
  RE_Callbacks cb = {NULL, on_progress, on_cancel, &prog};
  RE_Render *re = RE_render_new(scene, &(RE_RenderOptions){.callbacks = &cb});
  int warned = 0;
  print_new_warnings(scene, &warned);
  if (!re) {
    const RE_StatusCode why = RE_scene_error_status(scene);
    int rc = why == RE_ERROR_SCENE || why == RE_ERROR_ARGUMENT ? EXIT_BAD_INPUT : EXIT_FAILED;
    if (why == RE_ERROR_CANCELLED && stop_signal) rc = stopped("while preparing");
    else fprintf(stderr, "biclouds: error: %s: %s\n", scene_path, RE_scene_error(scene));
    RE_scene_free(scene);
    return rc;
  }
  if (stop_signal) {
    RE_render_free(re);
    RE_scene_free(scene);
    return stopped("while preparing");
  }
  st = RE_render_frame(re, &cb);
  if (prog.tty) fprintf(stderr, "\n");
  print_new_warnings(scene, &warned);
  if (st != RE_OK) {
    int rc = EXIT_FAILED;
    if (st == RE_ERROR_CANCELLED && stop_signal) rc = stopped("while rendering");
    else fprintf(stderr, "biclouds: error: %s\n", RE_render_error(re));
    RE_render_free(re);
    RE_scene_free(scene);
    return rc;
  }
  if (stop_signal) return stopped("after rendering");
  writing = 1;
  st = RE_image_write(re, path, fmt, err, sizeof(err));
  writing = 0;
  if (st != RE_OK) {
    fprintf(stderr, "biclouds: error: %s\n", err);
    RE_render_free(re);
    RE_scene_free(scene);
    return EXIT_FAILED;
  }
  RE_Stats s;
  RE_render_stats(re, &s);
  printf("Saved: '%s'\n", path);
  printf("Time: %.3f s (prepare %.3f s, render %.3f s) | %dx%d | threads %d | tiles %d\n",
         s.time_prepare + s.time_render, s.time_prepare, s.time_render, RE_render_width(re),
         RE_render_height(re), s.threads, s.tiles);
  printf("Samples: camera %llu | face hits %llu | surface shades %llu | shadow rays %llu | "
         "packets %llu (rays alone %llu) | non-finite replaced %llu\n",
         (unsigned long long)s.camera_samples, (unsigned long long)s.facelist_hits,
         (unsigned long long)s.surface_shades, (unsigned long long)s.shadow_rays,
         (unsigned long long)s.camera_packets, (unsigned long long)s.packet_lanes_alone,
         (unsigned long long)s.nonfinite_replaced);
  printf("Clouds: segments %llu | volume samples %llu | lit %llu | skipped empty %llu | "
         "texture evals %llu | shadow march %llu | halos %llu | estimated %llu\n",
         (unsigned long long)s.cloud_segments, (unsigned long long)s.volume_samples,
         (unsigned long long)s.lit_samples, (unsigned long long)s.empty_samples_skipped,
         (unsigned long long)s.texture_evals, (unsigned long long)s.shadow_march_samples,
         (unsigned long long)s.halo_shades, (unsigned long long)s.samples_estimated);
  if (s.empty_cells_bounded + s.empty_cells_dense > 0) {
    printf("Empty space: cells bounded %llu, dense at centre %llu, empty %llu | samples looked "
           "up %llu | proven empty %llu\n",
           (unsigned long long)s.empty_cells_bounded, (unsigned long long)s.empty_cells_dense,
           (unsigned long long)s.empty_cells_proven, (unsigned long long)s.empty_grid_lookups,
           (unsigned long long)s.samples_proven_empty);
  }
  if (s.thick_cells + s.refined_cells > 0) {
    printf("Thick cells: %llu, refined %llu, sub-cells %llu, end probes %llu\n",
           (unsigned long long)s.thick_cells, (unsigned long long)s.refined_cells,
           (unsigned long long)s.thick_subcells, (unsigned long long)s.end_probes);
  }
  if (s.voxel_grids > 0) {
    printf("Voxels: grids %llu | %.1f MiB\n", (unsigned long long)s.voxel_grids,
           (double)s.voxel_bytes / 1048576.0);
  }
  if (s.light_cache_nodes > 0 || s.light_cache_reused) {
    printf("Light cache: nodes %llu | %.1f MiB | build steps %llu | lookups %llu (marched %llu) | "
           "reused %llu\n",
           (unsigned long long)s.light_cache_nodes, (double)s.light_cache_bytes / 1048576.0,
           (unsigned long long)s.light_cache_steps, (unsigned long long)s.light_cache_lookups,
           (unsigned long long)s.light_cache_marched, (unsigned long long)s.light_cache_reused);
  }
  if (s.ms_nodes > 0) {
    printf("Multiple scattering: radiance nodes %llu, walks %llu, vertices %llu, lookups %llu\n",
           (unsigned long long)s.ms_nodes, (unsigned long long)s.ms_walks,
           (unsigned long long)s.ms_vertices, (unsigned long long)s.ms_lookups);
  }
  if (s.ms_octave_terms > 0) {
    printf("Multiple scattering: octave terms %llu (beyond the first, per lamp light)\n",
           (unsigned long long)s.ms_octave_terms);
  }
  RE_render_free(re);
  RE_scene_free(scene);
  return 0;
}

/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds: render a BI Clouds scene file without Blender, in the manner of
 * Blender's command line:
 *   biclouds -b scene.json -o out/frame_ -f 1 [-t threads] [-F EXR|EXR_HALF|PNG|PNG16]
 * Exit status: 0 rendered, 1 failed (I/O, memory), 2 bad input (the scene). */
#include <errno.h>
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
  const int pct = (int)(f * 100.0f + 0.5f);
  if (!p->tty || pct == p->last) return;
  p->last = pct;
  const int width = 40, fill = pct * width / 100;
  char bar[64];
  for (int i = 0; i < width; i++) bar[i] = i < fill ? '#' : '.';
  bar[width] = '\0';
  fprintf(stderr, "\r[%s] %3d%%", bar, pct);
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

  char err[2048];
  RE_Scene *scene = NULL;
  RE_StatusCode st = RE_scenefile_read(scene_path, &scene, err, sizeof(err));
  if (st != RE_OK) {
    fprintf(stderr, "biclouds: error: %s: %s\n", scene_path, err);
    return st == RE_ERROR_NOMEM ? EXIT_FAILED : EXIT_BAD_INPUT;
  }
  if (have_frame) RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "frame", frame);
  else {
    double f;
    RE_scene_get_float(scene, RE_DATA_SETTINGS, 0, "frame", &f);
    frame = (int)f;
  }
  if (threads >= 0) RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "threads", threads);
  if (write_scene) {
    st = RE_scenefile_write(scene, write_scene, err, sizeof(err));
    if (st != RE_OK) fprintf(stderr, "biclouds: error: %s\n", err);
    RE_scene_free(scene);
    return st == RE_OK ? 0 : EXIT_FAILED;
  }

  RE_Render *re = RE_render_new(scene);
  for (int i = 0; i < RE_scene_warning_count(scene); i++)
    fprintf(stderr, "biclouds: warning: %s\n", RE_scene_warning(scene, i));
  if (!re) {
    fprintf(stderr, "biclouds: error: %s: %s\n", scene_path, RE_scene_error(scene));
    RE_scene_free(scene);
    return EXIT_BAD_INPUT;
  }
  Progress prog = {!quiet && isatty(2), -1};
  RE_Callbacks cb = {NULL, on_progress, NULL, &prog};
  st = RE_render_frame(re, &cb);
  if (prog.tty) fprintf(stderr, "\n");
  if (st != RE_OK) {
    fprintf(stderr, "biclouds: error: %s\n", RE_render_error(re));
    RE_render_free(re);
    RE_scene_free(scene);
    return EXIT_FAILED;
  }
  char path[4096];
  output_path(out_pattern, frame, ext, path, sizeof(path));
  st = RE_image_write(re, path, fmt, err, sizeof(err));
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
         "packets %llu (rays alone %llu)\n",
         (unsigned long long)s.camera_samples, (unsigned long long)s.facelist_hits,
         (unsigned long long)s.surface_shades, (unsigned long long)s.shadow_rays,
         (unsigned long long)s.camera_packets, (unsigned long long)s.packet_lanes_alone);
  printf("Clouds: segments %llu | volume samples %llu | lit %llu | skipped empty %llu | "
         "texture evals %llu | shadow march %llu | halos %llu\n",
         (unsigned long long)s.cloud_segments, (unsigned long long)s.volume_samples,
         (unsigned long long)s.lit_samples, (unsigned long long)s.empty_samples_skipped,
         (unsigned long long)s.texture_evals, (unsigned long long)s.shadow_march_samples,
         (unsigned long long)s.halo_shades);
  if (s.empty_cells_bounded + s.empty_cells_dense > 0) {
    printf("Empty space: cells bounded %llu, dense at centre %llu, empty %llu | samples looked "
           "up %llu | proven empty %llu\n",
           (unsigned long long)s.empty_cells_bounded, (unsigned long long)s.empty_cells_dense,
           (unsigned long long)s.empty_cells_proven, (unsigned long long)s.empty_grid_lookups,
           (unsigned long long)s.samples_proven_empty);
  }
  if (s.light_cache_nodes > 0 || s.light_cache_reused) {
    printf("Light cache: nodes %llu | %.1f MiB | build steps %llu | lookups %llu | reused %llu\n",
           (unsigned long long)s.light_cache_nodes, (double)s.light_cache_bytes / 1048576.0,
           (unsigned long long)s.light_cache_steps, (unsigned long long)s.light_cache_lookups,
           (unsigned long long)s.light_cache_reused);
  }
  if (s.nonfinite_values > 0) {
    fprintf(stderr, "biclouds: warning: %llu pass values came out NaN or infinite and were "
            "replaced (a bug: please report the scene)\n", (unsigned long long)s.nonfinite_values);
  }
  RE_render_free(re);
  RE_scene_free(scene);
  return 0;
}

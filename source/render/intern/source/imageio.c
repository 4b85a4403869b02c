/* SPDX-License-Identifier: GPL-2.0-or-later
 * Image output: OpenEXR through OpenEXR's C API (OpenEXRCore) and PNG
 * through libpng.  Files are written under a temporary name and renamed, so
 * a failed write never leaves a half-written image behind. */
#include <OpenEXR/openexr.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <png.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "RE_imageio.h"
#include "RE_render.h"
#include "render.h"

static RE_StatusCode io_fail(char *errbuf, int errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static RE_StatusCode io_fail(char *errbuf, int errlen, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  if (errbuf && errlen > 0) vsnprintf(errbuf, (size_t)errlen, fmt, ap);
  va_end(ap);
  return RE_ERROR_IO;
}

/* IEEE 754 binary32 -> binary16, round to nearest even; overflow -> Inf. */
static uint16_t float_to_half(float f)
{
  uint32_t x;
  memcpy(&x, &f, 4);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t absx = x & 0x7FFFFFFFu;
  if (absx >= 0x7F800000u) return (uint16_t)(sign | 0x7C00u | (absx > 0x7F800000u ? 0x200u : 0));
  if (absx >= 0x477FF000u) return (uint16_t)(sign | 0x7C00u); /* rounds above 65504 */
  if (absx < 0x38800000u) {                                  /* subnormal half or zero */
    if (absx < 0x33000000u) return (uint16_t)sign;
    const uint32_t mant = (absx & 0x007FFFFFu) | 0x00800000u;
    const int shift = 126 - (int)(absx >> 23);                /* 14..24 */
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) h++;
    return (uint16_t)(sign | h);
  }
  uint32_t h = ((absx - 0x38000000u) >> 13);
  const uint32_t rem = absx & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) h++;
  return (uint16_t)(sign | h);
}

#define HALF_MAX 65504.0f

/* The passes' channels: 4 + 1 + 4 + 3 = 12 today. */
#define EXR_MAX_CHANNELS 64

typedef struct ExrChannel {
  char name[96];
  const Pass *pass; /* the pass it is read from */
  int chan;         /* its channel in the pass */
  void *lines;      /* one chunk's scanlines of it, top row first */
} ExrChannel;

/* OpenEXR readers take a chunk whose stored size equals its raw size for an
 * uncompressed one (OpenEXR's own writer stores such chunks raw: the C++
 * library's Compressor use, and the file layout document), so a ZIP stream
 * exactly as long as the data reads back as garbage.  The chunk is stored
 * raw whenever compressing does not shrink it.  The library's ZIP routine
 * leaves packed_buffer (the raw chunk) untouched. */
typedef struct ExrCompress {
  exr_result_t (*zip)(exr_encode_pipeline_t *enc); /* the library's routine */
} ExrCompress;

static exr_result_t compress_or_store(exr_encode_pipeline_t *enc)
{
  const ExrCompress *cz = enc->encoding_user_data;
  const exr_result_t rv = cz->zip(enc);
  if (rv != EXR_ERR_SUCCESS || enc->compressed_bytes < enc->packed_bytes) return rv;
  if (!enc->compressed_buffer || enc->compressed_alloc_size < enc->packed_bytes)
    return EXR_ERR_OUT_OF_MEMORY;
  memcpy(enc->compressed_buffer, enc->packed_buffer, enc->packed_bytes);
  enc->compressed_bytes = enc->packed_bytes;
  return EXR_ERR_SUCCESS;
}

/* Copy scanlines y0 <= y < y1 (top row first) of every channel into its
 * chunk buffer. */
static void fill_chunk(const RE_Render *re, ExrChannel *chans, int nch, int half, int y0, int y1)
{
  const int w = re->width, h = re->height;
  for (int c = 0; c < nch; c++) {
    const Pass *pass = chans[c].pass;
    for (int y = y0; y < y1; y++) {
      const float *src = &pass->rect[(size_t)(h - 1 - y) * w * pass->channels + chans[c].chan];
      const size_t row = (size_t)(y - y0) * w;
      for (int x = 0; x < w; x++) {
        const float v = src[(size_t)x * pass->channels];
        /* half's largest finite value: no Inf reaches a file (sky depth 1e10) */
        if (half) ((uint16_t *)chans[c].lines)[row + x] = float_to_half(fminf(fmaxf(v, -HALF_MAX), HALF_MAX));
        else ((float *)chans[c].lines)[row + x] = v;
      }
    }
  }
}

/* The channels of re's passes into chans (at most EXR_MAX_CHANNELS), named
 * R, G, B, A for Combined, Z for Depth, "Pass.C" for the others.  Returns
 * their count. */
static int exr_channels(const RE_Render *re, ExrChannel chans[EXR_MAX_CHANNELS])
{
  int nch = 0;
  for (int p = 0; p < PASS_TOT; p++) {
    const Pass *pass = &re->passes[p];
    for (int c = 0; c < pass->channels && nch < EXR_MAX_CHANNELS; c++) {
      ExrChannel *ch = &chans[nch++];
      if (p == PASS_COMBINED) snprintf(ch->name, sizeof(ch->name), "%c", pass->chan[c]);
      else if (p == PASS_DEPTH) snprintf(ch->name, sizeof(ch->name), "Z");
      else snprintf(ch->name, sizeof(ch->name), "%s.%c", pass->name, pass->chan[c]);
      ch->pass = pass;
      ch->chan = c;
      ch->lines = NULL;
    }
  }
  return nch;
}

/* Start writing tmp: one ZIP-compressed scanline part of w x h with the
 * channels chans[0..nch-1] (half or float), its header written; the part
 * in *r_part, its scanlines per chunk in *r_lines. */
static exr_result_t exr_begin(exr_context_t *ctx, const char *tmp, const ExrChannel *chans,
                              int nch, int half, int w, int h, int *r_part, int32_t *r_lines)
{
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  exr_result_t rv = exr_start_write(ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
  if (rv == EXR_ERR_SUCCESS) rv = exr_add_part(*ctx, "", EXR_STORAGE_SCANLINE, r_part);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_initialize_required_attr_simple(*ctx, *r_part, w, h, EXR_COMPRESSION_ZIP);
  for (int c = 0; c < nch && rv == EXR_ERR_SUCCESS; c++)
    rv = exr_add_channel(*ctx, *r_part, chans[c].name, half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT,
                         EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(*ctx);
  if (rv == EXR_ERR_SUCCESS) rv = exr_get_scanlines_per_chunk(*ctx, *r_part, r_lines);
  return rv;
}

/* Point the encoder's channels at our chunk buffers: the library orders
 * channels by name, so each is matched to ours by its name. */
static exr_result_t exr_bind_channels(exr_encode_pipeline_t *enc, const ExrChannel *chans,
                                      int nch, int half, int w)
{
  const size_t esize = half ? 2 : 4;
  for (int c = 0; c < enc->channel_count; c++) {
    exr_coding_channel_info_t *ci = &enc->channels[c];
    const ExrChannel *src = NULL;
    for (int k = 0; k < nch; k++) {
      if (strcmp(chans[k].name, ci->channel_name) == 0) src = &chans[k];
    }
    if (!src) return EXR_ERR_INVALID_ARGUMENT;
    ci->encode_from_ptr = src->lines;
    ci->user_pixel_stride = (int32_t)esize;
    ci->user_line_stride = (int32_t)(w * esize);
    ci->user_data_type = half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
    ci->user_bytes_per_element = (int16_t)esize;
  }
  return EXR_ERR_SUCCESS;
}

/* Encode and write re's scanlines, `lines` per chunk, through the channels'
 * buffers; ZIP chunks that do not shrink are stored raw (compress_or_store). */
static exr_result_t exr_write_chunks(const RE_Render *re, exr_context_t ctx, int part,
                                     ExrChannel *chans, int nch, int half, int32_t lines)
{
  const int w = re->width, h = re->height;
  exr_encode_pipeline_t enc;
  memset(&enc, 0, sizeof(enc));
  ExrCompress cz = {NULL};
  int enc_init = 0;
  exr_result_t rv = EXR_ERR_SUCCESS;
  for (int y = 0; y < h && rv == EXR_ERR_SUCCESS; y += lines) {
    exr_chunk_info_t cinfo;
    rv = exr_write_scanline_chunk_info(ctx, part, y, &cinfo);
    if (rv != EXR_ERR_SUCCESS) break;
    rv = enc_init ? exr_encoding_update(ctx, part, &cinfo, &enc)
                  : exr_encoding_initialize(ctx, part, &cinfo, &enc);
    if (rv != EXR_ERR_SUCCESS) break;
    fill_chunk(re, chans, nch, half, y, y + lines < h ? y + lines : h);
    rv = exr_bind_channels(&enc, chans, nch, half, w);
    if (rv != EXR_ERR_SUCCESS) break;
    if (!enc_init) {
      rv = exr_encoding_choose_default_routines(ctx, part, &enc);
      if (rv == EXR_ERR_SUCCESS && enc.compress_fn) {
        cz.zip = enc.compress_fn;
        enc.compress_fn = compress_or_store;
        enc.encoding_user_data = &cz;
      }
    }
    enc_init = 1;
    if (rv == EXR_ERR_SUCCESS) rv = exr_encoding_run(ctx, part, &enc);
  }
  if (enc_init) exr_encoding_destroy(ctx, &enc);
  return rv;
}

static RE_StatusCode write_exr(const RE_Render *re, const char *tmp, const char *path, int half,
                               char *errbuf, int errlen)
{
  const int w = re->width, h = re->height;
  const size_t esize = half ? 2 : 4;
  ExrChannel chans[EXR_MAX_CHANNELS];
  const int nch = exr_channels(re, chans);
  exr_context_t ctx = NULL;
  int part = 0;
  int32_t lines = 1;
  exr_result_t rv = exr_begin(&ctx, tmp, chans, nch, half, w, h, &part, &lines);
  int nomem = 0;
  for (int c = 0; c < nch && rv == EXR_ERR_SUCCESS; c++) {
    chans[c].lines = malloc((size_t)lines * w * esize);
    if (!chans[c].lines) nomem = 1, rv = EXR_ERR_OUT_OF_MEMORY;
  }
  if (rv == EXR_ERR_SUCCESS) rv = exr_write_chunks(re, ctx, part, chans, nch, half, lines);
  const exr_result_t frv = ctx ? exr_finish(&ctx) : EXR_ERR_SUCCESS;
  for (int i = 0; i < nch; i++) free(chans[i].lines);
  if (nomem) return io_fail(errbuf, errlen, "out of memory writing '%s'", path);
  if (rv != EXR_ERR_SUCCESS || frv != EXR_ERR_SUCCESS)
    return io_fail(errbuf, errlen, "OpenEXR could not write '%s': %s", path,
                   exr_get_default_error_message(rv ? rv : frv));
  return RE_OK;
}

/* sRGB transfer function (IEC 61966-2-1) */
static float srgb_encode(float v)
{
  if (!(v > 0.0f)) return 0.0f;
  if (v >= 1.0f) return 1.0f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.0f / 2.4f) - 0.055f;
}

static RE_StatusCode write_png(const RE_Render *re, const char *tmp, const char *path,
                               int bits16, char *errbuf, int errlen)
{
  const int w = re->width, h = re->height;
  const float *rect = re->passes[PASS_COMBINED].rect;
  const int premul = re->rs->alpha_mode != ALPHA_KEY;
  const size_t bpr = (size_t)w * 4 * (bits16 ? 2 : 1);
  unsigned char *row = malloc(bpr);
  FILE *f = fopen(tmp, "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
  png_infop info = png ? png_create_info_struct(png) : NULL;
  if (!row || !f || !png || !info) {
    free(row);
    if (f) fclose(f);
    png_destroy_write_struct(&png, &info);
    return io_fail(errbuf, errlen, "could not open '%s' for writing: %s", tmp,
                   f ? "out of memory" : strerror(errno));
  }
  if (setjmp(png_jmpbuf(png))) {
    free(row);
    fclose(f);
    png_destroy_write_struct(&png, &info);
    return io_fail(errbuf, errlen, "libpng failed writing '%s'", path);
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, bits16 ? 16 : 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < h; y++) {
    const float *src = &rect[(size_t)(h - 1 - y) * w * 4];
    for (int x = 0; x < w; x++) {
      const float a = src[4 * x + 3];
      for (int k = 0; k < 4; k++) {
        float v = src[4 * x + k];
        if (k < 3) v = srgb_encode((premul && a > 0.0f) ? v / a : v);
        else v = v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
        if (bits16) {
          const unsigned q = (unsigned)lrintf(v * 65535.0f);
          row[8 * x + 2 * k] = (unsigned char)(q >> 8);
          row[8 * x + 2 * k + 1] = (unsigned char)(q & 0xFF);
        }
        else {
          row[4 * x + k] = (unsigned char)lrintf(v * 255.0f);
        }
      }
    }
    png_write_row(png, row);
  }
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  free(row);
  if (fclose(f) != 0)
    return io_fail(errbuf, errlen, "could not finish writing '%s': %s", path, strerror(errno));
  return RE_OK;
}

/* The temporary file's name: "<path>" TEMP_MARK "<pid>". */
#define TEMP_MARK ".biclouds-tmp"

int RE_image_temp_path(const char *path, char *buf, int len)
{
  const int n = snprintf(buf, (size_t)len, "%s" TEMP_MARK "%ld", path, (long)getpid());
  return n >= 0 && n < len;
}

/* The folder of path ("." when it names none) into dir. */
static int dir_of(const char *path, char *dir, size_t len)
{
  const char *slash = strrchr(path, '/');
  if (!slash) return snprintf(dir, len, ".") < (int)len;
  if (slash == path) return snprintf(dir, len, "/") < (int)len;
  return snprintf(dir, len, "%.*s", (int)(slash - path), path) < (int)len;
}

int RE_image_remove_stale_temps(const char *path)
{
  char dir[4096];
  if (!dir_of(path, dir, sizeof(dir))) return 0;
  const char *slash = strrchr(path, '/');
  const char *base = slash ? slash + 1 : path;
  const size_t nbase = strlen(base), nmark = strlen(TEMP_MARK);
  DIR *d = opendir(dir);
  if (!d) return 0;
  int removed = 0;
  for (struct dirent *e; (e = readdir(d));) {
    const char *name = e->d_name;
    if (strncmp(name, base, nbase) || strncmp(name + nbase, TEMP_MARK, nmark)) continue;
    const char *digits = name + nbase + nmark;
    char *end;
    errno = 0;
    const long pid = strtol(digits, &end, 10);
    if (*digits == '\0' || *end != '\0' || errno || pid <= 0) continue;
    /* a writer still running keeps its file: only dead processes' (or ours) */
    if (pid != (long)getpid() && !(kill((pid_t)pid, 0) != 0 && errno == ESRCH)) continue;
    char full[8192];
    if (snprintf(full, sizeof(full), "%s/%s", dir, name) >= (int)sizeof(full)) continue;
    if (unlink(full) == 0) removed++;
  }
  closedir(d);
  return removed;
}

RE_StatusCode RE_image_check_output(const char *path, char *errbuf, int errlen)
{
  char dir[4096], tmp[4096];
  struct stat st;
  if (!path || !*path) return io_fail(errbuf, errlen, "no output path given");
  if (!dir_of(path, dir, sizeof(dir)) || !RE_image_temp_path(path, tmp, sizeof(tmp)))
    return io_fail(errbuf, errlen, "output path '%s' is too long", path);
  if (stat(dir, &st) != 0)
    return io_fail(errbuf, errlen, "cannot write '%s': folder '%s': %s", path, dir, strerror(errno));
  if (!S_ISDIR(st.st_mode))
    return io_fail(errbuf, errlen, "cannot write '%s': '%s' is not a folder", path, dir);
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
    return io_fail(errbuf, errlen, "cannot write '%s': it is a folder", path);
  const int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd < 0) return io_fail(errbuf, errlen, "cannot write '%s': %s", path, strerror(errno));
  close(fd);
  unlink(tmp);
  return RE_OK;
}

RE_StatusCode RE_image_write(const RE_Render *re, const char *path, RE_ImageFormat format,
                             char *errbuf, int errlen)
{
  char tmp[4096];
  if (!RE_image_temp_path(path, tmp, sizeof(tmp)))
    return io_fail(errbuf, errlen, "output path '%s' is too long", path);
  RE_StatusCode st;
  switch (format) {
    case RE_IMAGE_EXR_FLOAT:
    case RE_IMAGE_EXR_HALF: st = write_exr(re, tmp, path, format == RE_IMAGE_EXR_HALF, errbuf, errlen); break;
    case RE_IMAGE_PNG8:
    case RE_IMAGE_PNG16: st = write_png(re, tmp, path, format == RE_IMAGE_PNG16, errbuf, errlen); break;
    default: return io_fail(errbuf, errlen, "unknown image format %d", (int)format);
  }
  if (st == RE_OK && rename(tmp, path) != 0)
    st = io_fail(errbuf, errlen, "could not write '%s': %s", path, strerror(errno));
  if (st != RE_OK) unlink(tmp);
  return st;
}

/* SPDX-License-Identifier: GPL-2.0-or-later
 * libFuzzer target: the scene-file reader and scene validation must reject
 * any input cleanly (message, no crash, no leak, no undefined behaviour).
 * Built and run by tests/test_fuzz.py with clang -fsanitize=fuzzer,address,undefined. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "RE_scene.h"
#include "RE_scenefile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  char err[512];
  RE_Scene *scene = NULL;
  if (RE_scenefile_read_string(text, &scene, err, sizeof(err)) == RE_OK) {
    RE_scene_validate(scene);
    RE_scene_free(scene);
  }
  else if (err[0] == '\0') {
    abort(); /* a failure must say why */
  }
  free(text);
  return 0;
}

/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field table of textures.  Placeholder until the texture module lands. */
#include "props.h"
#include "render_types.h"

static const char *const type_items[] = {"NONE", NULL};

static const PropDef texture_defs[] = {
    {"type", PROP_ENUM, offsetof(Tex, type), {0}, 0, 0, type_items, 0, "texture type"},
};

const PropTable prop_table_texture = {RE_DATA_TEXTURE, "textures", sizeof(Tex), texture_defs,
                                      PROP_COUNT(texture_defs)};

/* SPDX-License-Identifier: GPL-2.0-or-later
 * Noise bases of BI's procedural textures: Blender Original, Original Perlin,
 * Improved Perlin (Perlin 2002 "Improving Noise" algorithm), Voronoi F1-F4,
 * F2-F1, Crackle, cell noise; turbulence; the Musgrave fractals (Musgrave,
 * "Texturing & Modeling: A Procedural Approach", ch. "Procedural Fractal
 * Terrains"); distorted noise.
 *
 * All arithmetic is single precision and ordered as Blender's, so values agree
 * with Blender 3.4.1's Texture.evaluate to < 1e-6, mostly bit for bit (tests/test_textures.py).
 *
 * The lattice tables below are not published anywhere we could read: they were
 * recovered by evaluating Blender 3.4.1 (tests/blender/texture_recover_tables.py):
 * - noise_hash: the lattice permutation.  Blender Original noise's gradient at
 *   lattice point L is noise_grad[hash[Lz + hash[Ly + hash[Lx]]]]; each
 *   gradient was measured from two evaluations per lattice edge (the noise is
 *   an exact cubic there) and the permutation solved from z-runs of gradients.
 *   Improved Perlin uses the same permutation (verified), Original Perlin too,
 *   shifted by 10000 mod 256 = 16 through its "+10000" lattice set-up.
 * - Original Perlin turned out to use the same gradient table, indexed by
 *   (bz + hash[by + hash[bx]]) & 255 directly; both measurements of each gradient
 *   (31 samples per lattice edge, least squares) agree to ~1e-7.
 * - noise_cellpoint: the feature point of each Voronoi cell, fitted by least
 *   squares to the squared-distance F1 at 24 points 0.04..0.08 around it.
 * Every measured value sits within ~1e-7 of a six-decimal number (the tables
 * were evidently written with six decimals), so they are stored rounded to six
 * decimals: the measured noise is reproduced to float precision. */
#include <limits.h>
#include <math.h>

#include "texture.h"

/* the lattice tables (noise_hash, noise_grad, improved_grad) */
#include "texture_noise_tables.h"

/* Feature point of each Voronoi cell within the cell; six decimals */
static const float noise_cellpoint[256][3] = {
    {0.536902f, 0.020915f, 0.501445f},
    {0.216316f, 0.517036f, 0.822466f},
    {0.965315f, 0.377313f, 0.678764f},
    {0.744545f, 0.097731f, 0.396357f},
    {0.247202f, 0.520897f, 0.613396f},
    {0.542124f, 0.146813f, 0.255489f},
    {0.810868f, 0.638641f, 0.980742f},
    {0.292316f, 0.357948f, 0.114382f},
    {0.861377f, 0.629634f, 0.722530f},
    {0.714103f, 0.048549f, 0.075668f},
    {0.564920f, 0.162026f, 0.054466f},
    {0.411738f, 0.156897f, 0.887657f},
    {0.599368f, 0.074249f, 0.170277f},
    {0.225799f, 0.393154f, 0.301348f},
    {0.057434f, 0.293849f, 0.442745f},
    {0.150002f, 0.398732f, 0.184582f},
    {0.915200f, 0.630984f, 0.974040f},
    {0.117228f, 0.795520f, 0.763238f},
    {0.158982f, 0.616211f, 0.250825f},
    {0.906539f, 0.316874f, 0.676205f},
    {0.234720f, 0.667673f, 0.792225f},
    {0.273671f, 0.119363f, 0.199131f},
    {0.856716f, 0.828554f, 0.900718f},
    {0.705960f, 0.635923f, 0.989433f},
    {0.027261f, 0.283507f, 0.113426f},
    {0.388115f, 0.900176f, 0.637741f},
    {0.438802f, 0.715490f, 0.043692f},
    {0.202640f, 0.378325f, 0.450325f},
    {0.471832f, 0.147803f, 0.906899f},
    {0.524178f, 0.784981f, 0.051483f},
    {0.893369f, 0.596895f, 0.275635f},
    {0.391483f, 0.844673f, 0.103061f},
    {0.257322f, 0.708390f, 0.504091f},
    {0.199517f, 0.660339f, 0.376071f},
    {0.038880f, 0.531293f, 0.216116f},
    {0.138672f, 0.907737f, 0.807994f},
    {0.659582f, 0.915264f, 0.449075f},
    {0.627128f, 0.480173f, 0.380942f},
    {0.018843f, 0.211808f, 0.569701f},
    {0.082294f, 0.689488f, 0.573060f},
    {0.593859f, 0.216080f, 0.373159f},
    {0.108117f, 0.595539f, 0.021768f},
    {0.380297f, 0.948125f, 0.377833f},
    {0.319699f, 0.315249f, 0.972805f},
    {0.792270f, 0.445396f, 0.845323f},
    {0.372186f, 0.096147f, 0.689405f},
    {0.423958f, 0.055675f, 0.117940f},
    {0.328456f, 0.605808f, 0.631768f},
    {0.372170f, 0.213723f, 0.032700f},
    {0.447257f, 0.440661f, 0.728488f},
    {0.299853f, 0.148599f, 0.649212f},
    {0.498381f, 0.049921f, 0.496112f},
    {0.607142f, 0.562595f, 0.990246f},
    {0.739659f, 0.108633f, 0.978156f},
    {0.209814f, 0.258436f, 0.876021f},
    {0.309260f, 0.600673f, 0.713597f},
    {0.576967f, 0.641402f, 0.853930f},
    {0.029173f, 0.418111f, 0.581593f},
    {0.008394f, 0.589904f, 0.661574f},
    {0.979326f, 0.275724f, 0.111109f},
    {0.440472f, 0.120839f, 0.521602f},
    {0.648308f, 0.284575f, 0.204501f},
    {0.153286f, 0.822444f, 0.300786f},
    {0.303906f, 0.364717f, 0.209038f},
    {0.916831f, 0.900245f, 0.600685f},
    {0.890002f, 0.581660f, 0.431154f},
    {0.705569f, 0.551250f, 0.417075f},
    {0.403749f, 0.696652f, 0.292652f},
    {0.911372f, 0.690922f, 0.323718f},
    {0.036773f, 0.258976f, 0.274265f},
    {0.225076f, 0.628965f, 0.351644f},
    {0.065158f, 0.080340f, 0.467271f},
    {0.130643f, 0.385914f, 0.919315f},
    {0.253821f, 0.966163f, 0.017439f},
    {0.392610f, 0.478792f, 0.978185f},
    {0.072691f, 0.982009f, 0.097987f},
    {0.731533f, 0.401233f, 0.107570f},
    {0.349587f, 0.479122f, 0.700598f},
    {0.481751f, 0.788429f, 0.706864f},
    {0.120086f, 0.562691f, 0.981797f},
    {0.001223f, 0.192120f, 0.451543f},
    {0.173092f, 0.108960f, 0.549594f},
    {0.587892f, 0.657534f, 0.396365f},
    {0.125153f, 0.666420f, 0.385823f},
    {0.890916f, 0.436729f, 0.128114f},
    {0.369598f, 0.759096f, 0.044677f},
    {0.904752f, 0.088052f, 0.621148f},
    {0.005047f, 0.452331f, 0.162032f},
    {0.494238f, 0.523349f, 0.741829f},
    {0.698450f, 0.452316f, 0.563487f},
    {0.819776f, 0.492160f, 0.004210f},
    {0.647158f, 0.551475f, 0.362995f},
    {0.177937f, 0.814722f, 0.727729f},
    {0.867126f, 0.997157f, 0.108149f},
    {0.085726f, 0.796024f, 0.665075f},
    {0.362462f, 0.323124f, 0.043718f},
    {0.042357f, 0.315030f, 0.328954f},
    {0.870845f, 0.683186f, 0.467922f},
    {0.514894f, 0.809971f, 0.631979f},
    {0.176571f, 0.366320f, 0.850621f},
    {0.505555f, 0.749551f, 0.750830f},
    {0.401714f, 0.481216f, 0.438393f},
    {0.508832f, 0.867971f, 0.654581f},
    {0.058204f, 0.566454f, 0.084124f},
    {0.548539f, 0.902690f, 0.779571f},
    {0.562058f, 0.048082f, 0.863109f},
    {0.079290f, 0.713559f, 0.783496f},
    {0.265266f, 0.672089f, 0.786939f},
    {0.143048f, 0.086196f, 0.876129f},
    {0.408708f, 0.229312f, 0.629995f},
    {0.206665f, 0.207308f, 0.710079f},
    {0.341704f, 0.264921f, 0.028748f},
    {0.629222f, 0.470173f, 0.726228f},
    {0.125243f, 0.328249f, 0.794187f},
    {0.741340f, 0.489895f, 0.189396f},
    {0.724654f, 0.092841f, 0.039809f},
    {0.860126f, 0.247701f, 0.655331f},
    {0.964121f, 0.672536f, 0.044522f},
    {0.690567f, 0.837238f, 0.631520f},
    {0.953734f, 0.352484f, 0.289026f},
    {0.034152f, 0.852575f, 0.098454f},
    {0.795529f, 0.452181f, 0.826159f},
    {0.186993f, 0.820725f, 0.440328f},
    {0.922137f, 0.704592f, 0.915437f},
    {0.738183f, 0.733461f, 0.193798f},
    {0.929213f, 0.161390f, 0.318547f},
    {0.888751f, 0.430968f, 0.740837f},
    {0.193544f, 0.872253f, 0.563074f},
    {0.274598f, 0.347805f, 0.666176f},
    {0.449831f, 0.800991f, 0.588727f},
    {0.052296f, 0.714761f, 0.420620f},
    {0.570325f, 0.057550f, 0.210888f},
    {0.407312f, 0.662848f, 0.924382f},
    {0.895958f, 0.775198f, 0.688605f},
    {0.025721f, 0.301913f, 0.791408f},
    {0.500602f, 0.831984f, 0.828509f},
    {0.642093f, 0.494174f, 0.525880f},
    {0.446365f, 0.440063f, 0.763114f},
    {0.630358f, 0.223943f, 0.333806f},
    {0.906033f, 0.498306f, 0.241278f},
    {0.427640f, 0.772683f, 0.198082f},
    {0.225379f, 0.503894f, 0.436599f},
    {0.016503f, 0.803725f, 0.189878f},
    {0.291095f, 0.499114f, 0.151573f},
    {0.079031f, 0.904618f, 0.708535f},
    {0.273900f, 0.067419f, 0.317124f},
    {0.936499f, 0.716511f, 0.543845f},
    {0.939909f, 0.826574f, 0.715090f},
    {0.154864f, 0.750150f, 0.845808f},
    {0.648108f, 0.556564f, 0.644757f},
    {0.140873f, 0.799167f, 0.632989f},
    {0.444245f, 0.471978f, 0.435910f},
    {0.359793f, 0.216241f, 0.007633f},
    {0.337236f, 0.857863f, 0.380247f},
    {0.092517f, 0.799973f, 0.919000f},
    {0.296798f, 0.096989f, 0.854831f},
    {0.165369f, 0.568475f, 0.216855f},
    {0.020457f, 0.835511f, 0.538039f},
    {0.999742f, 0.620226f, 0.244053f},
    {0.060399f, 0.323007f, 0.294874f},
    {0.988899f, 0.384919f, 0.735655f},
    {0.773428f, 0.549776f, 0.292882f},
    {0.660611f, 0.593507f, 0.621118f},
    {0.175269f, 0.682119f, 0.794493f},
    {0.868197f, 0.632150f, 0.807823f},
    {0.509656f, 0.482035f, 0.001780f},
    {0.259126f, 0.358002f, 0.280263f},
    {0.192985f, 0.290367f, 0.208111f},
    {0.917633f, 0.114422f, 0.925491f},
    {0.981110f, 0.255570f, 0.974862f},
    {0.016629f, 0.552599f, 0.575741f},
    {0.612978f, 0.615965f, 0.803615f},
    {0.772334f, 0.089745f, 0.838812f},
    {0.634542f, 0.113709f, 0.755832f},
    {0.577589f, 0.667489f, 0.529834f},
    {0.325660f, 0.817597f, 0.316557f},
    {0.335093f, 0.737363f, 0.260951f},
    {0.737073f, 0.049540f, 0.735541f},
    {0.988891f, 0.299116f, 0.147695f},
    {0.417271f, 0.940811f, 0.524160f},
    {0.857968f, 0.176403f, 0.244835f},
    {0.485759f, 0.033353f, 0.280319f},
    {0.750688f, 0.755809f, 0.924208f},
    {0.095956f, 0.962504f, 0.275584f},
    {0.173715f, 0.942716f, 0.706721f},
    {0.078464f, 0.576716f, 0.804667f},
    {0.559249f, 0.900611f, 0.646904f},
    {0.432111f, 0.927885f, 0.383277f},
    {0.269973f, 0.114244f, 0.574867f},
    {0.150703f, 0.241855f, 0.272871f},
    {0.199950f, 0.079719f, 0.868566f},
    {0.962833f, 0.789122f, 0.320025f},
    {0.905554f, 0.234876f, 0.991356f},
    {0.061913f, 0.732911f, 0.785960f},
    {0.874074f, 0.069035f, 0.658632f},
    {0.309901f, 0.023676f, 0.791603f},
    {0.764661f, 0.661278f, 0.319583f},
    {0.829650f, 0.117091f, 0.903124f},
    {0.982098f, 0.161631f, 0.193576f},
    {0.670428f, 0.857390f, 0.003760f},
    {0.572578f, 0.222162f, 0.114551f},
    {0.420118f, 0.530404f, 0.470682f},
    {0.525527f, 0.764281f, 0.040596f},
    {0.443275f, 0.501124f, 0.816161f},
    {0.417467f, 0.332172f, 0.447565f},
    {0.614591f, 0.559246f, 0.805295f},
    {0.226342f, 0.155065f, 0.714630f},
    {0.160925f, 0.760001f, 0.453456f},
    {0.093869f, 0.406092f, 0.264801f},
    {0.720370f, 0.743388f, 0.373269f},
    {0.403098f, 0.911923f, 0.897249f},
    {0.147038f, 0.753037f, 0.516093f},
    {0.739257f, 0.175018f, 0.045768f},
    {0.735857f, 0.801330f, 0.927708f},
    {0.240977f, 0.591870f, 0.921831f},
    {0.540733f, 0.149100f, 0.423152f},
    {0.806876f, 0.397081f, 0.061100f},
    {0.811630f, 0.044899f, 0.460915f},
    {0.961202f, 0.822098f, 0.971524f},
    {0.867608f, 0.773604f, 0.226616f},
    {0.686286f, 0.926972f, 0.411613f},
    {0.267873f, 0.081937f, 0.226124f},
    {0.295664f, 0.374594f, 0.533240f},
    {0.237876f, 0.669629f, 0.599083f},
    {0.513081f, 0.878719f, 0.201577f},
    {0.721296f, 0.495038f, 0.079760f},
    {0.965959f, 0.233090f, 0.052496f},
    {0.714748f, 0.887844f, 0.308724f},
    {0.972885f, 0.723337f, 0.453089f},
    {0.914474f, 0.704063f, 0.823198f},
    {0.834769f, 0.906561f, 0.919600f},
    {0.100601f, 0.307564f, 0.901977f},
    {0.468879f, 0.265376f, 0.885188f},
    {0.683875f, 0.868623f, 0.081032f},
    {0.466835f, 0.199087f, 0.663437f},
    {0.812241f, 0.311337f, 0.821361f},
    {0.356628f, 0.898054f, 0.160781f},
    {0.222539f, 0.714889f, 0.490287f},
    {0.984915f, 0.951755f, 0.964097f},
    {0.641795f, 0.815472f, 0.852732f},
    {0.862074f, 0.051108f, 0.440139f},
    {0.323207f, 0.517171f, 0.562984f},
    {0.115295f, 0.743103f, 0.977914f},
    {0.337596f, 0.440694f, 0.535879f},
    {0.959427f, 0.351427f, 0.704361f},
    {0.010826f, 0.131162f, 0.577080f},
    {0.349572f, 0.774892f, 0.425796f},
    {0.072697f, 0.500001f, 0.267322f},
    {0.909654f, 0.206176f, 0.223987f},
    {0.937698f, 0.323423f, 0.117501f},
    {0.490308f, 0.474372f, 0.689943f},
    {0.168671f, 0.719417f, 0.188928f},
    {0.330464f, 0.265273f, 0.446271f},
    {0.171933f, 0.176133f, 0.474616f},
    {0.140182f, 0.114246f, 0.905043f},
    {0.713870f, 0.555261f, 0.951333f},
};

#define HASH(i) ((int)noise_hash[(i) & 255])

/* Floats of magnitude 2^23 and above are whole numbers (24-bit significand). */
#define NOISE_WHOLE_FLOATS 8388608.0f
/* int's range as floats: [-2^31, 2^31). */
#define NOISE_INT_LO -2147483648.0f
#define NOISE_INT_HI 2147483648.0f

/* floorf without the libm call (x86-64 without SSE4.1 has no floor
 * instruction), for every float: below 2^23 through the (int) truncation,
 * from 2^23 up (and infinities, NaN) x itself, which is whole already.  So the
 * lattice fraction x - ffloor(x) is 0 there, as Blender's floor() gives. */
static inline float ffloor(float x)
{
  if (!(fabsf(x) < NOISE_WHOLE_FLOATS)) return x;
  const int i = (int)x;
  return (float)(x < (float)i ? i - 1 : i);
}

/* The lattice index of a float: (int)f inside int's range; outside it (and for
 * NaN) INT_MIN, the "integer indefinite" that x86-64's cvttss2si / cvttsd2si
 * return, which is what Blender's x86-64 build computes for its (int) casts of
 * coordinates beyond 2^31 (measured with Texture.evaluate: tests/test_textures.py
 * "huge").  C leaves that cast undefined, so it is spelt out here. */
static inline int lattice_int(float f)
{
  return (f >= NOISE_INT_LO && f < NOISE_INT_HI) ? (int)f : INT_MIN;
}

/* ------------------------------------------------------ Blender Original */

/* Gradient noise 0..1 with cubic weights 1 - 3t^2 + 2|t|^3 per axis, 0.5 at the
 * lattice points, clamped to 0..1. */
static float noise_blender(float x, float y, float z)
{
  const float fx = ffloor(x), fy = ffloor(y), fz = ffloor(z);
  const float ox = x - fx, oy = y - fy, oz = z - fz;
  const float jx = ox - 1.0f, jy = oy - 1.0f, jz = oz - 1.0f;
  const int ix = lattice_int(fx), iy = lattice_int(fy), iz = lattice_int(fz);
  float cn1 = ox * ox, cn2 = oy * oy, cn3 = oz * oz;
  float cn4 = jx * jx, cn5 = jy * jy, cn6 = jz * jz;
  cn1 = 1.0f - 3.0f * cn1 + 2.0f * cn1 * ox;
  cn2 = 1.0f - 3.0f * cn2 + 2.0f * cn2 * oy;
  cn3 = 1.0f - 3.0f * cn3 + 2.0f * cn3 * oz;
  cn4 = 1.0f - 3.0f * cn4 - 2.0f * cn4 * jx;
  cn5 = 1.0f - 3.0f * cn5 - 2.0f * cn5 * jy;
  cn6 = 1.0f - 3.0f * cn6 - 2.0f * cn6 * jz;
  /* the indices' low 8 bits first (all the hash uses), so no sum overflows */
  const int ly = iy & 255, lz = iz & 255;
  const int b00 = HASH(HASH(ix) + ly), b10 = HASH(HASH(ix + 1) + ly);
  const int b01 = HASH(HASH(ix) + ly + 1), b11 = HASH(HASH(ix + 1) + ly + 1);
  const int b20 = lz, b21 = lz + 1;
  const float *h;
  float n = 0.5f, w;
#define CORNER(wt, b, px, py, pz) \
  w = (wt); \
  h = noise_grad[HASH(b)]; \
  n += w * (h[0] * (px) + h[1] * (py) + h[2] * (pz))
  CORNER(cn1 * cn2 * cn3, b20 + b00, ox, oy, oz);
  CORNER(cn1 * cn2 * cn6, b21 + b00, ox, oy, jz);
  CORNER(cn1 * cn5 * cn3, b20 + b01, ox, jy, oz);
  CORNER(cn1 * cn5 * cn6, b21 + b01, ox, jy, jz);
  CORNER(cn4 * cn2 * cn3, b20 + b10, jx, oy, oz);
  CORNER(cn4 * cn2 * cn6, b21 + b10, jx, oy, jz);
  CORNER(cn4 * cn5 * cn3, b20 + b11, jx, jy, oz);
  CORNER(cn4 * cn5 * cn6, b21 + b11, jx, jy, jz);
#undef CORNER
  if (n < 0.0f) n = 0.0f;
  else if (n > 1.0f) n = 1.0f;
  return n;
}

/* ------------------------------------------------------ Original Perlin */

/* Perlin's 1985 lattice offset: coordinates + 10000 keep (int) truncation a floor
 * for x > -10000 (and, in single precision, quantise the fraction to 2^-10: part
 * of Blender's values, so reproduced).  Below -10000 the lattice index is the
 * truncation but the fraction is taken from the floor, as Blender measures. */
#define PERLIN_OFFSET 10000.0f

static inline float scurve(float t) { return t * t * (3.0f - 2.0f * t); }
static inline float lerpf(float t, float a, float b) { return a + t * (b - a); }

/* Perlin's original gradient noise, times 1.5 (Blender's scale: about -1..1). */
static float noise_perlin(float x, float y, float z)
{
  float t;
  t = x + PERLIN_OFFSET;
  const int bx0 = lattice_int(t) & 255, bx1 = (bx0 + 1) & 255;
  const float rx0 = t - ffloor(t), rx1 = rx0 - 1.0f;
  t = y + PERLIN_OFFSET;
  const int by0 = lattice_int(t) & 255, by1 = (by0 + 1) & 255;
  const float ry0 = t - ffloor(t), ry1 = ry0 - 1.0f;
  t = z + PERLIN_OFFSET;
  const int bz0 = lattice_int(t) & 255, bz1 = (bz0 + 1) & 255;
  const float rz0 = t - ffloor(t), rz1 = rz0 - 1.0f;
  const int i = HASH(bx0), j = HASH(bx1);
  const int b00 = HASH(i + by0), b10 = HASH(j + by0), b01 = HASH(i + by1), b11 = HASH(j + by1);
  const float sx = scurve(rx0), sy = scurve(ry0), sz = scurve(rz0);
  const float *q;
  float u, v, a, b, c, d;
#define AT(qq, rx, ry, rz) ((rx) * (qq)[0] + (ry) * (qq)[1] + (rz) * (qq)[2])
  q = noise_grad[(b00 + bz0) & 255]; u = AT(q, rx0, ry0, rz0);
  q = noise_grad[(b10 + bz0) & 255]; v = AT(q, rx1, ry0, rz0);
  a = lerpf(sx, u, v);
  q = noise_grad[(b01 + bz0) & 255]; u = AT(q, rx0, ry1, rz0);
  q = noise_grad[(b11 + bz0) & 255]; v = AT(q, rx1, ry1, rz0);
  b = lerpf(sx, u, v);
  c = lerpf(sy, a, b);
  q = noise_grad[(b00 + bz1) & 255]; u = AT(q, rx0, ry0, rz1);
  q = noise_grad[(b10 + bz1) & 255]; v = AT(q, rx1, ry0, rz1);
  a = lerpf(sx, u, v);
  q = noise_grad[(b01 + bz1) & 255]; u = AT(q, rx0, ry1, rz1);
  q = noise_grad[(b11 + bz1) & 255]; v = AT(q, rx1, ry1, rz1);
  b = lerpf(sx, u, v);
  d = lerpf(sy, a, b);
#undef AT
  return 1.5f * lerpf(sz, c, d);
}

/* ------------------------------------------------------ Improved Perlin */

static inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

/* Perlin 2002: the 12 edge gradients (plus 4 repeats) chosen by the low 4 bits
 * of the hash: improved_grad in texture_noise_tables.h. */
static inline float grad(int hash, float x, float y, float z)
{
  const float *g = improved_grad[hash & 15];
  return g[0] * x + g[1] * y + g[2] * z;
}

static float noise_improved(float x, float y, float z)
{
  const float fx = ffloor(x), fy = ffloor(y), fz = ffloor(z);
  const int X = lattice_int(fx) & 255, Y = lattice_int(fy) & 255, Z = lattice_int(fz) & 255;
  x -= fx;
  y -= fy;
  z -= fz;
  const float u = fade(x), v = fade(y), w = fade(z);
  const int A = HASH(X) + Y, AA = HASH(A) + Z, AB = HASH(A + 1) + Z;
  const int B = HASH(X + 1) + Y, BA = HASH(B) + Z, BB = HASH(B + 1) + Z;
  return lerpf(w,
               lerpf(v, lerpf(u, grad(HASH(AA), x, y, z), grad(HASH(BA), x - 1, y, z)),
                     lerpf(u, grad(HASH(AB), x, y - 1, z), grad(HASH(BB), x - 1, y - 1, z))),
               lerpf(v,
                     lerpf(u, grad(HASH(AA + 1), x, y, z - 1),
                           grad(HASH(BA + 1), x - 1, y, z - 1)),
                     lerpf(u, grad(HASH(AB + 1), x, y - 1, z - 1),
                           grad(HASH(BB + 1), x - 1, y - 1, z - 1))));
}

/* -------------------------------------------------------------- Voronoi */

static inline float dist_metric(int metric, float x, float y, float z, float e)
{
  switch (metric) {
    case VOR_DIST_SQUARED: return x * x + y * y + z * z;
    case VOR_MANHATTAN: return fabsf(x) + fabsf(y) + fabsf(z);
    case VOR_CHEBYCHEV: {
      float t, r = fabsf(x);
      t = fabsf(y);
      if (t > r) r = t;
      t = fabsf(z);
      if (t > r) r = t;
      return r;
    }
    case VOR_MINK_HALF: {
      const float d = sqrtf(fabsf(x)) + sqrtf(fabsf(y)) + sqrtf(fabsf(z));
      return d * d;
    }
    case VOR_MINK_FOUR: {
      const float x2 = x * x, y2 = y * y, z2 = z * z;
      return sqrtf(sqrtf(x2 * x2 + y2 * y2 + z2 * z2));
    }
    case VOR_MINKOVSKY:
      return powf(powf(fabsf(x), e) + powf(fabsf(y), e) + powf(fabsf(z), e), 1.0f / e);
    case VOR_DIST:
    default: return sqrtf(x * x + y * y + z * z);
  }
}

/* The feature point of cell (x, y, z); the sums modulo 2^32 (only their low 8
 * bits matter), so an index near INT_MAX (tex_voronoi) cannot overflow. */
static inline const float *cellpoint(int x, int y, int z)
{
  const unsigned h = (unsigned)HASH(z) + (unsigned)y;
  return noise_cellpoint[HASH((unsigned)HASH(h) + (unsigned)x)];
}

/* "No distance yet": larger than any distance within the 27 cells searched. */
#define VORONOI_FAR 1e10f

void tex_voronoi(float x, float y, float z, int metric, float mexp, float r_da[4],
                 float r_pa[12])
{
  const int xi = lattice_int(ffloor(x)), yi = lattice_int(ffloor(y)), zi = lattice_int(ffloor(z));
  r_da[0] = r_da[1] = r_da[2] = r_da[3] = VORONOI_FAR;
  for (int i = 0; i < 12; i++) r_pa[i] = 0.0f;
  /* The 27 cells index - 1 .. index + 1 per axis; at a lattice index INT_MIN
   * (a coordinate beyond int's range, lattice_int, or exactly -2^31) Blender's
   * x86-64 build visits the one index INT_MAX on that axis (its loop starts at
   * index - 1, wrapped, and stops once the index before the step is not below
   * index + 1: measured, F1 = 2^32 at x = -2^31 and one cell's distance at all
   * three axes beyond 2^31). */
  const int nx = xi == INT_MIN ? 1 : 3, ny = yi == INT_MIN ? 1 : 3, nz = zi == INT_MIN ? 1 : 3;
  const int x0 = xi == INT_MIN ? INT_MAX : xi - 1, y0 = yi == INT_MIN ? INT_MAX : yi - 1,
            z0 = zi == INT_MIN ? INT_MAX : zi - 1;
  for (int a = 0; a < nx; a++) {
    const int xx = x0 + a;
    for (int b = 0; b < ny; b++) {
      const int yy = y0 + b;
      for (int c = 0; c < nz; c++) {
        const int zz = z0 + c;
        const float *p = cellpoint(xx, yy, zz);
        const float px = p[0] + (float)xx, py = p[1] + (float)yy, pz = p[2] + (float)zz;
        const float d = dist_metric(metric, x - px, y - py, z - pz, mexp);
        int k = 4;
        while (k > 0 && d < r_da[k - 1]) k--;
        if (k == 4) continue;
        for (int m = 3; m > k; m--) {
          r_da[m] = r_da[m - 1];
          r_pa[3 * m] = r_pa[3 * m - 3];
          r_pa[3 * m + 1] = r_pa[3 * m - 2];
          r_pa[3 * m + 2] = r_pa[3 * m - 1];
        }
        r_da[k] = d;
        r_pa[3 * k] = px;
        r_pa[3 * k + 1] = py;
        r_pa[3 * k + 2] = pz;
      }
    }
  }
}

/* ----------------------------------------------------------- cell noise */

/* Nudge so that points exactly on a cell boundary (integer coordinates, common
 * in textures of flat meshes) fall consistently into one cell: Blender's values. */
#define CELL_NUDGE_ADD 0.000001f
#define CELL_NUDGE_MUL 1.00001f

float tex_cell_noise(float x, float y, float z)
{
  x = (x + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  y = (y + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  z = (z + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  const int xi = lattice_int(ffloor(x)), yi = lattice_int(ffloor(y)), zi = lattice_int(ffloor(z));
  /* integer hash of the cell (the classic 15731 / 789221 / 1376312589 lattice hash) */
  unsigned n = (unsigned)xi + (unsigned)yi * 1301u + (unsigned)zi * 314159u;
  n ^= n << 13;
  return (float)(n * (n * n * 15731u + 789221u) + 1376312589u) / 4294967296.0f;
}

void tex_cell_noise_v3(float x, float y, float z, float r_col[3])
{
  x = (x + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  y = (y + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  z = (z + CELL_NUDGE_ADD) * CELL_NUDGE_MUL;
  const float *p = cellpoint(lattice_int(ffloor(x)), lattice_int(ffloor(y)), lattice_int(ffloor(z)));
  r_col[0] = p[0];
  r_col[1] = p[1];
  r_col[2] = p[2];
}

/* ---------------------------------------------------------------- bases */

/* Crackle: F2 - F1 times 10, saturated at 1 (BI_FACTS). */
#define CRACKLE_GAIN 10.0f

static float voronoi_basis(int basis, float x, float y, float z)
{
  float da[4], pa[12];
  tex_voronoi(x, y, z, VOR_DIST, 0.0f, da, pa);
  switch (basis) {
    case NOISE_VORONOI_F1: return da[0];
    case NOISE_VORONOI_F2: return da[1];
    case NOISE_VORONOI_F3: return da[2];
    case NOISE_VORONOI_F4: return da[3];
    case NOISE_VORONOI_F2F1: return da[1] - da[0];
    default: {
      const float t = CRACKLE_GAIN * (da[1] - da[0]);
      return t > 1.0f ? 1.0f : t;
    }
  }
}

float tex_noise_basis(int basis, float x, float y, float z)
{
  switch (basis) {
    case NOISE_PERLIN: return 0.5f + 0.5f * noise_perlin(x, y, z);
    case NOISE_IMPROVED: return 0.5f + 0.5f * noise_improved(x, y, z);
    case NOISE_VORONOI_F1:
    case NOISE_VORONOI_F2:
    case NOISE_VORONOI_F3:
    case NOISE_VORONOI_F4:
    case NOISE_VORONOI_F2F1:
    case NOISE_VORONOI_CRACKLE: return voronoi_basis(basis, x, y, z);
    case NOISE_CELL: return tex_cell_noise(x, y, z);
    case NOISE_BLENDER:
    default: return noise_blender(x, y, z);
  }
}

float tex_noise_basis_signed(int basis, float x, float y, float z)
{
  switch (basis) {
    case NOISE_PERLIN: return noise_perlin(x, y, z);
    case NOISE_IMPROVED: return noise_improved(x, y, z);
    default: return 2.0f * tex_noise_basis(basis, x, y, z) - 1.0f;
  }
}

/* Blender Original is sampled at +1 on every axis (before the noise size). */
#define BLENDER_NOISE_OFFSET 1.0f

float tex_noise_generic(float size, float x, float y, float z, int hard, int basis)
{
  if (basis == NOISE_BLENDER) {
    x += BLENDER_NOISE_OFFSET;
    y += BLENDER_NOISE_OFFSET;
    z += BLENDER_NOISE_OFFSET;
  }
  if (size != 0.0f) {
    const float s = 1.0f / size;
    x *= s;
    y *= s;
    z *= s;
  }
  const float n = tex_noise_basis(basis, x, y, z);
  return hard ? fabsf(2.0f * n - 1.0f) : n;
}

float tex_turbulence(float size, float x, float y, float z, int depth, int hard, int basis)
{
  if (basis == NOISE_BLENDER) {
    x += BLENDER_NOISE_OFFSET;
    y += BLENDER_NOISE_OFFSET;
    z += BLENDER_NOISE_OFFSET;
  }
  if (size != 0.0f) {
    const float s = 1.0f / size;
    x *= s;
    y *= s;
    z *= s;
  }
  float sum = 0.0f, amp = 1.0f, fscale = 1.0f;
  for (int i = 0; i <= depth; i++, amp *= 0.5f, fscale *= 2.0f) {
    float t = tex_noise_basis(basis, fscale * x, fscale * y, fscale * z);
    if (hard) t = fabsf(2.0f * t - 1.0f);
    sum += t * amp;
  }
  return sum * tex_turbulence_norm(depth);
}

/* ------------------------------------------------------------- Musgrave */

float tex_mg_fbm(float x, float y, float z, float H, float lac, float oct, int basis)
{
  float value = 0.0f, pwr = 1.0f;
  const float pwHL = powf(lac, -H);
  for (int i = 0; i < (int)oct; i++) {
    value += tex_noise_basis_signed(basis, x, y, z) * pwr;
    pwr *= pwHL;
    x *= lac;
    y *= lac;
    z *= lac;
  }
  const float rmd = oct - floorf(oct);
  if (rmd != 0.0f) value += rmd * tex_noise_basis_signed(basis, x, y, z) * pwr;
  return value;
}

float tex_mg_multi_fractal(float x, float y, float z, float H, float lac, float oct, int basis)
{
  float value = 1.0f, pwr = 1.0f;
  const float pwHL = powf(lac, -H);
  for (int i = 0; i < (int)oct; i++) {
    value *= (pwr * tex_noise_basis_signed(basis, x, y, z) + 1.0f);
    pwr *= pwHL;
    x *= lac;
    y *= lac;
    z *= lac;
  }
  const float rmd = oct - floorf(oct);
  if (rmd != 0.0f) value *= (rmd * tex_noise_basis_signed(basis, x, y, z) * pwr + 1.0f);
  return value;
}

float tex_mg_hetero_terrain(float x, float y, float z, float H, float lac, float oct,
                            float offset, int basis)
{
  const float pwHL = powf(lac, -H);
  float pwr = pwHL;
  float value = offset + tex_noise_basis_signed(basis, x, y, z);
  x *= lac;
  y *= lac;
  z *= lac;
  for (int i = 1; i < (int)oct; i++) {
    const float increment = (tex_noise_basis_signed(basis, x, y, z) + offset) * pwr * value;
    value += increment;
    pwr *= pwHL;
    x *= lac;
    y *= lac;
    z *= lac;
  }
  const float rmd = oct - floorf(oct);
  if (rmd != 0.0f) {
    const float increment = (tex_noise_basis_signed(basis, x, y, z) + offset) * pwr * value;
    value += rmd * increment;
  }
  return value;
}

/* Hybrid multifractal stops adding octaves once the weight is negligible. */
#define MG_HYBRID_MIN_WEIGHT 0.001f

float tex_mg_hybrid_multi_fractal(float x, float y, float z, float H, float lac, float oct,
                                  float offset, float gain, int basis)
{
  const float pwHL = powf(lac, -H);
  float pwr = pwHL;
  float result = tex_noise_basis_signed(basis, x, y, z) + offset;
  float weight = gain * result;
  x *= lac;
  y *= lac;
  z *= lac;
  for (int i = 1; (weight > MG_HYBRID_MIN_WEIGHT) && (i < (int)oct); i++) {
    if (weight > 1.0f) weight = 1.0f;
    const float signal = (tex_noise_basis_signed(basis, x, y, z) + offset) * pwr;
    pwr *= pwHL;
    result += weight * signal;
    weight *= gain * signal;
    x *= lac;
    y *= lac;
    z *= lac;
  }
  const float rmd = oct - floorf(oct);
  if (rmd != 0.0f) result += rmd * ((tex_noise_basis_signed(basis, x, y, z) + offset) * pwr);
  return result;
}

float tex_mg_ridged_multi_fractal(float x, float y, float z, float H, float lac, float oct,
                                  float offset, float gain, int basis)
{
  const float pwHL = powf(lac, -H);
  float pwr = pwHL;
  float signal = offset - fabsf(tex_noise_basis_signed(basis, x, y, z));
  signal *= signal;
  float result = signal, weight;
  for (int i = 1; i < (int)oct; i++) {
    x *= lac;
    y *= lac;
    z *= lac;
    weight = signal * gain;
    if (weight > 1.0f) weight = 1.0f;
    else if (weight < 0.0f) weight = 0.0f;
    signal = offset - fabsf(tex_noise_basis_signed(basis, x, y, z));
    signal *= signal;
    signal *= weight;
    result += signal * pwr;
    pwr *= pwHL;
  }
  return result;
}

/* Offset of the three samples that make the random displacement vector. */
#define DIST_NOISE_OFFSET 13.5f

float tex_mg_distorted(float x, float y, float z, float distortion, int dist_basis, int basis)
{
  const float r0 = tex_noise_basis_signed(dist_basis, x + DIST_NOISE_OFFSET,
                                          y + DIST_NOISE_OFFSET, z + DIST_NOISE_OFFSET) *
                   distortion;
  const float r1 = tex_noise_basis_signed(dist_basis, x, y, z) * distortion;
  const float r2 = tex_noise_basis_signed(dist_basis, x - DIST_NOISE_OFFSET,
                                          y - DIST_NOISE_OFFSET, z - DIST_NOISE_OFFSET) *
                   distortion;
  return tex_noise_basis_signed(basis, x + r0, y + r1, z + r2);
}

// tile_chamfer.comp.glsl — the raster likelihood's in-pipeline chamfer sums
// (src/likelihood/shader_chamfer.cc), one work group per label layer.
//
// Reads:
//   labels: the renderer's GL_R8UI label layers (render/renderer.h
//     LabelLayers); layer i holds tile i at its top-left, non-zero = model;
//   tiles[i]: tile i's roi (x, y, width, height) in likelihood pixels, lying
//     inside the image, and the offset of its words in model_edges;
//   observed_distance: per image pixel (row-major), the observed edges'
//     truncated distance in fixed point (pixels * 2^fixed_shift);
//   observed_silhouette: the observed silhouette as bits, silhouette_row_words
//     words per image row (bit x - 32 k of word k for pixel x; the row's
//     last word is 0);
//   observed_edges: the observed edge pixels (image coordinates);
//   root_fixed[d2]: min(sqrt(d2), T) in fixed point for d2 = 0 .. T*T + 1.
// Writes, per tile, into model_edges from its offset: the model bits and the
// edge bits (height x ceil(width / 32) words each, row-major as
// observed_silhouette). Then sums[8 i .. 8 i + 7] = model edge pixels; sum
// over them of observed_distance (64 bits: low, high word); sum over the observed edge
// pixels of root_fixed[min(d2, T*T + 1)], d2 the squared distance to the
// nearest model edge pixel with |dx|, |dy| <= T (64 bits); model pixels;
// model pixels inside the observed silhouette (0 unless with_silhouette);
// 0. Integer sums, so the result does not depend on the order of the work.
//
// Edge rule (likelihood/chamfer.h ExtractTileEdges): a model pixel with a
// 4-neighbour that is not model; a neighbour outside the tile is not model
// unless it is also outside the image, where it counts as model.
#version 430 core

layout(local_size_x = 8) in;

struct TileInfo {
  ivec4 roi;
  uint edge_word_offset;
  uint unused0;
  uint unused1;
  uint unused2;
};

layout(binding = 0) uniform usampler2DArray labels;
layout(std430, binding = 0) readonly buffer Tiles { TileInfo tiles[]; };
layout(std430, binding = 1) readonly buffer ObservedDistance { uint observed_distance[]; };
layout(std430, binding = 2) readonly buffer ObservedSilhouette { uint observed_silhouette[]; };
layout(std430, binding = 3) readonly buffer ObservedEdges { ivec2 observed_edges[]; };
layout(std430, binding = 4) readonly buffer RootTable { uint root_fixed[]; };
layout(std430, binding = 5) coherent buffer ModelEdges { uint model_edges[]; };
layout(std430, binding = 6) writeonly buffer Sums { uint sums[]; };

uniform ivec2 image_size;
uniform int truncation;
uniform int num_observed_edges;
uniform int with_silhouette;
uniform int silhouette_row_words;

const int kInvocations = 8;
shared uint partial[kInvocations * 7];

void Add(inout uvec2 sum, uint value) {
  uint carry;
  sum.x = uaddCarry(sum.x, value, carry);
  sum.y += carry;
}

bool IsModel(int x, int y, int layer) { return texelFetch(labels, ivec3(x, y, layer), 0).r != 0u; }

// The squared column distance from column q to the nearest set bit of the
// row of bits at `base` (bit x - 32 k of word k for column x) within
// columns [low, high]; -1 when none is set.
int NearestColumnSquared(uint base, int q, int low, int high) {
  int best = -1;
  const int from = max(low, q);  // columns at or right of q
  for (int w = from >> 5; w <= (high >> 5) && from <= high; ++w) {
    uint bits = model_edges[base + uint(w)];
    if (w == (from >> 5)) bits &= ~0u << uint(from & 31);
    if (bits != 0u) {
      const int column = w * 32 + findLSB(bits);
      if (column <= high) best = (column - q) * (column - q);
      break;
    }
  }
  const int to = min(high, q - 1);  // columns left of q
  for (int w = to >> 5; w >= (low >> 5) && to >= low; --w) {
    uint bits = model_edges[base + uint(w)];
    if (w == (to >> 5) && (to & 31) != 31) bits &= (1u << uint((to & 31) + 1)) - 1u;
    if (bits != 0u) {
      const int column = w * 32 + findMSB(bits);
      if (column >= low) {
        const int d2 = (q - column) * (q - column);
        if (best < 0 || d2 < best) best = d2;
      }
      break;
    }
  }
  return best;
}

void main() {
  const int layer = int(gl_WorkGroupID.x);
  const int invocation = int(gl_LocalInvocationID.x);
  const TileInfo tile = tiles[layer];
  const ivec2 origin = tile.roi.xy;
  const int width = tile.roi.z;
  const int height = tile.roi.w;
  const bool left_border = origin.x <= 0;
  const bool right_border = origin.x + width >= image_size.x;
  const bool top_border = origin.y <= 0;
  const bool bottom_border = origin.y + height >= image_size.y;

  // 1. The tile's model pixels as bits, row-major: one item is 32 pixels of
  // a row (bit x - 32 k of word k for pixel x).
  const int t = truncation;
  const int row_words = (width + 31) / 32;
  const int bit_words = height * row_words;
  const uint model_base = tile.edge_word_offset;
  const uint edge_base = model_base + uint(bit_words);
  for (int item = invocation; item < bit_words; item += kInvocations) {
    const int y = item / row_words;
    const int x0 = (item % row_words) * 32;
    const int x1 = min(x0 + 32, width);
    uint bits = 0u;
    for (int x = x0; x < x1; ++x) {
      if (IsModel(x, y, layer)) bits |= 1u << uint(x - x0);
    }
    model_edges[model_base + uint(item)] = bits;
  }
  memoryBarrierBuffer();
  barrier();

  // 2. Edge bits by the 4-neighbour rule; the model-to-observation sum and
  // the silhouette counts.
  uint edge_count = 0u, model_area = 0u, intersection = 0u;
  uvec2 model_to_obs = uvec2(0u);
  const uint last_column_bit = 1u << uint((width - 1) & 31);
  for (int item = invocation; item < bit_words; item += kInvocations) {
    const int y = item / row_words;
    const int k = item % row_words;
    const uint at = model_base + uint(item);
    const uint m = model_edges[at];
    uint edges = 0u;
    if (m != 0u) {
      const uint up = y > 0 ? model_edges[at - uint(row_words)] : (top_border ? m : 0u);
      const uint down =
          y + 1 < height ? model_edges[at + uint(row_words)] : (bottom_border ? m : 0u);
      const uint left =
          (m << 1) | (k > 0 ? model_edges[at - 1u] >> 31 : (left_border ? 1u : 0u));
      uint right = (m >> 1) | (k + 1 < row_words ? model_edges[at + 1u] << 31 : 0u);
      if (k + 1 == row_words && right_border) right |= last_column_bit;
      edges = m & ~(up & down & left & right);
      model_area += uint(bitCount(m));
      edge_count += uint(bitCount(edges));
      const int image_y = origin.y + y, image_x = origin.x + k * 32;
      if (with_silhouette != 0) {
        const uint word = uint(image_y * silhouette_row_words + (image_x >> 5));
        const int shift = image_x & 31;
        uint inside = observed_silhouette[word] >> uint(shift);
        if (shift > 0) inside |= observed_silhouette[word + 1u] << uint(32 - shift);
        intersection += uint(bitCount(m & inside));
      }
      const int row_pixel = image_y * image_size.x + image_x;
      for (uint e = edges; e != 0u; e &= e - 1u) {
        Add(model_to_obs, observed_distance[row_pixel + findLSB(e)]);
      }
    }
    model_edges[edge_base + uint(item)] = edges;
  }
  memoryBarrierBuffer();
  barrier();

  // 3. Observation to model: the nearest edge pixel within the truncation,
  // rows outward from q's until no nearer pixel can remain.
  const uint far_index = uint(t * t + 1);
  uvec2 obs_to_model = uvec2(0u);
  for (int i = invocation; i < num_observed_edges; i += kInvocations) {
    const ivec2 q = observed_edges[i] - origin;
    const int first = max(0, q.x - t), last = min(width - 1, q.x + t);
    uint best = far_index;
    for (int dy = 0; dy <= t && uint(dy * dy) < best && first <= last; ++dy) {
      for (int side = 0; side < 2; ++side) {
        const int y = side == 0 ? q.y - dy : q.y + dy;
        if (y < 0 || y >= height || (side == 1 && dy == 0)) continue;
        const int dx2 = NearestColumnSquared(edge_base + uint(y * row_words), q.x, first, last);
        if (dx2 >= 0) best = min(best, uint(dx2 + dy * dy));
      }
    }
    Add(obs_to_model, root_fixed[min(best, far_index)]);
  }

  const int slot = invocation * 7;
  partial[slot + 0] = edge_count;
  partial[slot + 1] = model_to_obs.x;
  partial[slot + 2] = model_to_obs.y;
  partial[slot + 3] = obs_to_model.x;
  partial[slot + 4] = obs_to_model.y;
  partial[slot + 5] = model_area;
  partial[slot + 6] = intersection;
  memoryBarrierShared();
  barrier();
  if (invocation == 0) {
    uint edges = 0u, area = 0u, inside = 0u;
    uvec2 forward = uvec2(0u), backward = uvec2(0u);
    for (int k = 0; k < kInvocations; ++k) {
      const int s = k * 7;
      edges += partial[s + 0];
      Add(forward, partial[s + 1]);
      forward.y += partial[s + 2];
      Add(backward, partial[s + 3]);
      backward.y += partial[s + 4];
      area += partial[s + 5];
      inside += partial[s + 6];
    }
    const uint out_base = uint(layer) * 8u;
    sums[out_base + 0u] = edges;
    sums[out_base + 1u] = forward.x;
    sums[out_base + 2u] = forward.y;
    sums[out_base + 3u] = backward.x;
    sums[out_base + 4u] = backward.y;
    sums[out_base + 5u] = area;
    sums[out_base + 6u] = inside;
    sums[out_base + 7u] = 0u;
  }
}

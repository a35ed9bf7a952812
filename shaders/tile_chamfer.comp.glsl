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
//   observed_silhouette: per image pixel, 1 inside the observed silhouette;
//   observed_edges: the observed edge pixels (image coordinates);
//   root_fixed[d2]: min(sqrt(d2), T) in fixed point for d2 = 0 .. T*T + 1.
// Writes, per tile: the model edge pixels as bits (model_edges, column-major:
// word w of column c holds rows 32 w .. 32 w + 31, bit r - 32 w for row r),
// and sums[8 i .. 8 i + 7] = model edge pixels; sum over them of
// observed_distance (64 bits: low, high word); sum over the observed edge
// pixels of root_fixed[min(d2, T*T + 1)], d2 the squared distance to the
// nearest model edge pixel with |dx|, |dy| <= T (64 bits); model pixels;
// model pixels inside the observed silhouette (0 unless with_silhouette);
// 0. Integer sums, so the result does not depend on the order of the work.
//
// Edge rule (likelihood/chamfer.h ExtractTileEdges): a model pixel with a
// 4-neighbour that is not model; a neighbour outside the tile is not model
// unless it is also outside the image, where it counts as model.
#version 430 core

layout(local_size_x = 64) in;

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

const int kInvocations = 64;
shared uint partial[kInvocations * 7];

void Add(inout uvec2 sum, uint value) {
  uint carry;
  sum.x = uaddCarry(sum.x, value, carry);
  sum.y += carry;
}

bool IsModel(int x, int y, int layer) { return texelFetch(labels, ivec3(x, y, layer), 0).r != 0u; }

// The nearest row of column `base`'s set bits to row q within rows
// [low, high]; returns the squared row distance, or -1 when none is set.
int NearestRowSquared(uint base, int q, int low, int high) {
  int best = -1;
  const int from = max(low, q);  // rows at or below q (down the image)
  for (int w = from >> 5; w <= (high >> 5) && from <= high; ++w) {
    uint bits = model_edges[base + uint(w)];
    if (w == (from >> 5)) bits &= ~0u << uint(from & 31);
    if (bits != 0u) {
      const int row = w * 32 + findLSB(bits);
      if (row <= high) best = (row - q) * (row - q);
      break;
    }
  }
  const int to = min(high, q - 1);  // rows above q
  for (int w = to >> 5; w >= (low >> 5) && to >= low; --w) {
    uint bits = model_edges[base + uint(w)];
    if (w == (to >> 5) && (to & 31) != 31) bits &= (1u << uint((to & 31) + 1)) - 1u;
    if (bits != 0u) {
      const int row = w * 32 + findMSB(bits);
      if (row >= low) {
        const int d2 = (q - row) * (q - row);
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
  const int words = (height + 31) / 32;

  // Model edges, the model-to-observation sum and the silhouette counts: one
  // item is 32 rows of one column.
  uint edge_count = 0u, model_area = 0u, intersection = 0u;
  uvec2 model_to_obs = uvec2(0u);
  for (int item = invocation; item < width * words; item += kInvocations) {
    const int x = item % width;
    const int word = item / width;
    const int y0 = word * 32;
    const int y1 = min(y0 + 32, height);
    bool up = y0 > 0 ? IsModel(x, y0 - 1, layer) : top_border;
    bool centre = IsModel(x, y0, layer);
    uint bits = 0u;
    for (int y = y0; y < y1; ++y) {
      const bool down = y + 1 < height ? IsModel(x, y + 1, layer) : bottom_border;
      if (centre) {
        const int pixel = (origin.y + y) * image_size.x + origin.x + x;
        ++model_area;
        if (with_silhouette != 0) intersection += observed_silhouette[pixel];
        const bool left = x > 0 ? IsModel(x - 1, y, layer) : left_border;
        const bool right = x + 1 < width ? IsModel(x + 1, y, layer) : right_border;
        if (!(left && right && up && down)) {
          bits |= 1u << uint(y - y0);
          ++edge_count;
          Add(model_to_obs, observed_distance[pixel]);
        }
      }
      up = centre;
      centre = down;
    }
    model_edges[tile.edge_word_offset + uint(x * words + word)] = bits;
  }
  memoryBarrierBuffer();
  barrier();

  // Observation to model: nearest model edge pixel within the truncation.
  const int t = truncation;
  const uint far_index = uint(t * t + 1);
  uvec2 obs_to_model = uvec2(0u);
  for (int i = invocation; i < num_observed_edges; i += kInvocations) {
    const ivec2 q = observed_edges[i] - origin;
    const int low = max(0, q.y - t), high = min(height - 1, q.y + t);
    const int first = max(0, q.x - t), last = min(width - 1, q.x + t);
    // Columns outward from q's, until no nearer pixel can remain.
    uint best = far_index;
    for (int dx = 0; dx <= t && low <= high && uint(dx * dx) < best; ++dx) {
      for (int side = 0; side < 2; ++side) {
        const int c = side == 0 ? q.x - dx : q.x + dx;
        if (c < first || c > last || (side == 1 && dx == 0)) continue;
        const int dy2 = NearestRowSquared(tile.edge_word_offset + uint(c * words), q.y, low, high);
        if (dy2 >= 0) best = min(best, uint(dx * dx + dy2));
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

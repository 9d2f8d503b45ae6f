#pragma once
// Uniform cell grid for neighbour search, rebuilt every step by a counting sort (O(N), no
// allocation once sized). Cells are at least half a kernel support wide, so a particle's
// neighbours lie in the 5 x 5 x 5 cells around its own; half-support cells waste fewer
// distance checks than support-wide ones (27% of candidates are neighbours, not 15%).
// Periodic axes wrap, with the image shift
// applied to the separation. Neighbours are visited in a fixed order — cells in z, y, x
// order of offsets, then particles in counting-sort order — so every sum over neighbours is
// the same on any thread count (DESIGN.md §4).
//
// A field-scale domain (a 2 km x 1 km basin with 500 m of relief, cells of 1.5 m) has 1e8-1e9
// cells for 1e4-1e5 particles: an array per cell would cost more to clear each step than the
// physics. Such a grid is sparse: the particles are sorted by their cell's linear index (a
// stable radix sort, so particles of a cell keep their index order, exactly as the counting
// sort leaves them) and a row of cells is found by binary search in the sorted indices. The
// order of the neighbours, and so every sum, is the same in both forms, bit for bit; which form
// a grid takes is a matter of speed only.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/types.hpp"
#include "sph/candidate_filter.hpp"

namespace sphfdem {

class NeighbourGrid {
 public:
  // automatic: dense up to a few million cells, sparse beyond (the same neighbours in the same
  // order either way; tests force one form or the other).
  enum class Form { automatic, dense, sparse };
  NeighbourGrid(const Real3& min, const Real3& max, const Bool3& periodic, double support,
                Form form = Form::automatic);

  // Sorts particles 0..n-1 into cells; particles 0..n_marked-1 are counted per cell as well
  // (marked_near finds them).
  void build(const double* x, const double* y, const double* z, std::size_t n, std::size_t n_marked = 0);
  // As build (nothing marked), unless the positions are those of this call's last build, bit for
  // bit and from the same arrays: the grid a build would give is then the one there is, since a
  // build depends on the positions alone. A tank's walls never move, and their grid's build was
  // 2 % of a 2-thread step at 128k fluid particles. Returns whether it built.
  bool build_if_moved(const double* x, const double* y, const double* z, std::size_t n);
  // Marks anew, without sorting again: particle p of the last build is marked where mark[p] != 0
  // (sleeping deposits: the awake particles, sph_system.cpp).
  void remark(const std::uint8_t* mark);

  // Does any particle of the grid sit in the stencil around point p? (Walls with no fluid near
  // skip their sums.) The same answer as marked_near with every particle marked.
  bool occupied_near(double px, double py, double pz) const;

  // Is any particle other than `self` within the support of point p (the positions x, y, z)?
  // It stops at the first one: the spray count of a series row asks it of every particle, and
  // most have a neighbour in their own cell.
  bool has_other_within(std::uint32_t self, double px, double py, double pz, const double* x, const double* y,
                        const double* z) const {
    Range ranges[max_ranges];
    const int nr = stencil_ranges(px, py, pz, 0, ranges);
    for (int r = 0; r < nr; ++r) {
      const Range& g = ranges[r];
      for (std::uint32_t s = g.begin; s < g.end; ++s) {
        const std::uint32_t q = sorted_[s];
        const double dx = px - x[q] + g.sx, dy = py - y[q] + g.sy, dz = pz - z[q] + g.sz;
        if (q != self && dx * dx + dy * dy + dz * dz < support2_) return true;
      }
    }
    return false;
  }

  // True when the grid knows at once (the dense form's lookup) that no particle sits in the
  // stencil around p; false when some may, or when finding out would take a scan. A pass over
  // another grid's particles skips its visit on true (the fluid's wall pairs: most of a tank's
  // fluid is far from every wall).
  bool surely_empty_near(double px, double py, double pz) const {
    return !near_.empty() && near_at(px, py, pz) == 0;
  }

  // Cells per kernel support; the stencil reaches this many cells each way.
  static constexpr int reach = 2;
  static constexpr int max_ranges = (2 * reach + 1) * (2 * reach + 1) * 2;

  // The stencil's runs of sorted positions of the last cell visited, kept by a caller that
  // visits a cell's particles one after another (the pair passes keep one per slab; a slab runs
  // on one thread at a time). Used by the sparse form, whose stencil is the same for every
  // particle of a cell and costs two binary searches a row: at field scale (the G62 flow at
  // 0.6 m) that was two thirds of a step. The ranges come out the same, cached or not.
  class StencilCache {
    friend class NeighbourGrid;
    const NeighbourGrid* grid = nullptr;
    std::uint64_t build = 0;
    std::size_t cell = 0;
    int count = 0;
    CandidateRange ranges[max_ranges];
    // A closed x axis: the stencil's occupied rows around the last cell's (y, z) row, which the
    // next cells along x share (the sorted order runs along x), and their runs of sorted positions.
    struct Row {
      std::uint32_t begin, end;
      std::uint64_t first_cell;
      double sy, sz;
    };
    std::uint64_t yz = ~std::uint64_t{0};
    int rows = 0;
    Row row[(2 * reach + 1) * (2 * reach + 1)];
  };

  // Does any marked particle sit in the stencil around point p?
  bool marked_near(double px, double py, double pz) const;

  // Calls f(j, dx, dy, dz, r2) for every particle j within the support of point (px, py, pz),
  // with (dx, dy, dz) = p - x_j (periodic image applied) and r2 = |p - x_j|^2 < support^2.
  //
  // Why it is written this way (the order of the calls is that of the cell-by-cell loop, so
  // sums come out bit for bit the same):
  //  - the five cells of a stencil row along x are consecutive in the counting sort, so a row
  //    is one range of sorted particles (two where a periodic x side wraps), not five;
  //  - about a quarter of the candidates lie within the support, and a test that fails three
  //    times in four at random mispredicts often. The candidates are therefore filtered
  //    without a branch into a small buffer, and f runs over the buffer.
  template <class F>
  void for_each_neighbour(double px, double py, double pz, const double* x, const double* y, const double* z,
                          F&& f, StencilCache* cache = nullptr) const {
    visit(px, py, pz, x, y, z, 0, f, cache);
  }

  // The same neighbours in the same order, a buffer at a time (see
  // for_each_later_neighbour_batch below).
  template <class G>
  void for_each_neighbour_batch(double px, double py, double pz, const double* x, const double* y, const double* z,
                                G&& g, StencilCache* cache = nullptr) const {
    visit_batches(px, py, pz, x, y, z, 0, g, cache);
  }

  // The same for the particle at sorted position s (sorted()[s]) and only the neighbours after
  // it in the sorted order: over every s, each pair within the support once (the pair {i, j}
  // is found from the one of them that sorts first). Order and separations as above.
  // `cache`, if given, keeps the stencil of the last cell visited (see StencilCache).
  template <class F>
  void for_each_later_neighbour(std::uint32_t s, const double* x, const double* y, const double* z, F&& f,
                                StencilCache* cache = nullptr) const {
    const std::uint32_t p = sorted_[s];
    visit(x[p], y[p], z[p], x, y, z, s + 1, f, cache);
  }

  // The same neighbours in the same order, handed over a buffer at a time:
  // g(count, j, dx, dy, dz, r2) with arrays of `count` (at most buffer_capacity) entries, so that
  // the caller can compute a pair term for the whole buffer in one vector loop
  // (sph/pair_scalars.hpp) before it adds the terms up.
  template <class G>
  void for_each_later_neighbour_batch(std::uint32_t s, const double* x, const double* y, const double* z, G&& g,
                                      StencilCache* cache = nullptr) const {
    const std::uint32_t p = sorted_[s];
    visit_batches(x[p], y[p], z[p], x, y, z, s + 1, g, cache);
  }
  static constexpr int buffer_capacity = 128;

  // Whether the visits may use the vector candidate filter (sph/candidate_filter.hpp) where the
  // CPU has it (the default): the same neighbours in the same order either way; tests compare
  // the two. Takes effect at the next build.
  void use_vector_filter(bool on) { vector_ = on && candidate_filter_vector_available(); }
  bool vector_filter() const { return vector_; }

  // Particles in cell order (the order the arrays are permuted to when reordering).
  const std::vector<std::uint32_t>& sorted() const { return sorted_; }
  std::array<int, 3> cells() const { return n_; }
  bool sparse() const { return sparse_; }
  bool periodic(int axis) const { return periodic_[axis]; }
  double cell_size(int axis) const { return size_[axis]; }
  // The cell coordinates of particle p at the last build.
  std::array<int, 3> cell_of(std::uint32_t p) const {
    std::uint64_t c = sparse_ ? key_[p] : cell_of_[p];
    const int i = static_cast<int>(c % static_cast<std::uint64_t>(n_[0]));
    c /= static_cast<std::uint64_t>(n_[0]);
    return {i, static_cast<int>(c % static_cast<std::uint64_t>(n_[1])), static_cast<int>(c / static_cast<std::uint64_t>(n_[1]))};
  }

 private:
  // A run of sorted positions of one stencil row's x segment (sph/candidate_filter.hpp).
  using Range = CandidateRange;

  // The stencil around p as runs of sorted positions from `first` on, in the fixed z, y, x
  // order of offsets; returns their number.
  int stencil_ranges(double px, double py, double pz, std::uint32_t first, Range* ranges) const {
    int nr = 0;
    // The stencil is pruned by distance: a cell (or a whole row) whose nearest point is beyond
    // the support holds no neighbour, so it is skipped. A third of the 5 x 5 x 5 cells go, and
    // the candidates with them; what remains is visited in the same order, so every sum is the
    // same bit for bit. The sparse form is not pruned: there a row's run is found by binary
    // search, and bounds that change from particle to particle made the G62 flow at 0.6 m 5 %
    // slower (its first 8 s: 14.5-14.7 s against 13.85-13.87 s unpruned). g2[a][d] is a lower
    // bound of |p - q|^2 along axis a for every particle q of the cell at offset d - reach
    // (infinite beyond a closed side, zero along a periodic axis, which is not pruned). Along a
    // closed axis the bound falls towards p's own cell, where it is zero, and rises beyond it;
    // so the cells kept in a row, and the rows kept, are one run of offsets each, found by
    // counting.
    constexpr int w = 2 * reach + 1;
    const double pc[3] = {px, py, pz};
    if (closed_dense_) {
      // The common case in its own form, the same ranges with a third of the instructions (the
      // set-up was an eighth of a dam-break step): a dense grid with closed sides, and p's
      // stencil inside it, so that no cell is cut or wrapped and every shift is zero. The
      // bounds below are the general ones' expressions with the offsets put in.
      int c[3];
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        c[a] = cell_coord(pc[a], a);
        inside = inside && c[a] >= reach && c[a] < n_[a] - reach;
      }
      if (inside) {
        double g[3][w];
        for (int a = 0; a < 3; ++a) {
          const double f = pc[a] - (min_[a] + c[a] * size_[a]), sz = size_[a], slack = 1e-7 * size_[a];
          const double b2 = std::max(0.0, (f + sz) - slack), b1 = std::max(0.0, f - slack);
          const double a1 = std::max(0.0, (sz - f) - slack), a2 = std::max(0.0, (sz + (sz - f)) - slack);
          g[a][0] = b2 * b2, g[a][1] = b1 * b1, g[a][2] = 0.0, g[a][3] = a1 * a1, g[a][4] = a2 * a2;
        }
        const auto runs = [&](int a, double limit, int& lo, int& hi) {
          lo = reach - (g[a][0] < limit ? 1 : 0) - (g[a][1] < limit ? 1 : 0);
          hi = reach + (g[a][4] < limit ? 1 : 0) + (g[a][3] < limit ? 1 : 0);
        };
        const std::size_t nx = static_cast<std::size_t>(n_[0]), ny = static_cast<std::size_t>(n_[1]);
        const std::size_t corner = (static_cast<std::size_t>(c[2] - reach) * ny + static_cast<std::size_t>(c[1] - reach)) * nx +
                                   static_cast<std::size_t>(c[0] - reach);
        const std::uint32_t* start = cell_start_.data();
        int nr = 0;
        int k_lo, k_hi;
        runs(2, support2_, k_lo, k_hi);
        // A visit of the later neighbours (first > 0, p at a sorted position before first) skips
        // the rows below p's and the rows before p's in its own plane: their cells precede p's
        // in the linear order, so every run there ends before first and would be dropped. That
        // was half of the rows of every pair-once visit.
        const bool later = first > 0;
        if (later) k_lo = std::max(k_lo, reach);
        for (int dk = k_lo; dk <= k_hi; ++dk) {
          const double rz = support2_ - g[2][dk];
          int j_lo, j_hi;
          runs(1, rz, j_lo, j_hi);
          if (later && dk == reach) j_lo = std::max(j_lo, reach);
          for (int dj = j_lo; dj <= j_hi; ++dj) {
            int i_lo, i_hi;
            runs(0, rz - g[1][dj], i_lo, i_hi);
            const std::size_t row = corner + (static_cast<std::size_t>(dk) * ny + static_cast<std::size_t>(dj)) * nx;
            const std::uint32_t b = std::max(start[row + static_cast<std::size_t>(i_lo)], first);
            const std::uint32_t e = start[row + static_cast<std::size_t>(i_hi) + 1];
            if (b < e) ranges[nr++] = {b, e, 0.0, 0.0, 0.0};
          }
        }
        return nr;
      }
    }
    double g2[3][w];
    int cell[3][w];
    double shift[3][w];
    for (int a = 0; a < 3; ++a) {
      const int c = cell_coord(pc[a], a);
      // p's offset into its own cell (below 0 or above size_ where p lies outside a closed side
      // and is clamped to the edge cell): the cell d away is at least (|d| - 1) size_ + f away
      // below p and (d - 1) size_ + (size_ - f) above it; p's own cell, which may hold particles
      // outside the side as well, is at distance 0.
      const double f = pc[a] - (min_[a] + c * size_[a]);
      const double slack = 1e-7 * size_[a];
      for (int d = 0; d < w; ++d) {
        int k = c + d - reach;
        double sh = 0.0;
        const bool valid = wrap(k, sh, a);
        cell[a][d] = k, shift[a][d] = sh;
        const int o = d - reach;
        const double below = f + (-o - 1) * size_[a], above = (o - 1) * size_[a] + (size_[a] - f);
        const double gap = sparse_ || periodic_[a] || o == 0 ? 0.0 : std::max(0.0, (o < 0 ? below : above) - slack);
        g2[a][d] = valid ? gap * gap : std::numeric_limits<double>::infinity();
      }
    }
    // The run of offsets d whose bound along axis a is below limit: [reach - before, reach + after].
    const auto run = [&](int a, double limit, int& lo, int& hi) {
      int before = 0, after = 0;
      for (int d = 0; d < reach; ++d) before += g2[a][d] < limit ? 1 : 0, after += g2[a][w - 1 - d] < limit ? 1 : 0;
      lo = reach - before, hi = reach + after;
    };
    // x segments of a periodic x axis: the whole stencil width, cut where it wraps (as before the
    // pruning); a closed x axis has one segment a row, cut by distance.
    int pseg_lo[2] = {0, 0}, pseg_hi[2] = {0, 0}, pns = 0;
    double pseg_shift[2] = {0.0, 0.0};
    if (periodic_[0]) {
      for (int d = 0; d < w; ++d) {
        const int i = cell[0][d];
        if (pns > 0 && pseg_shift[pns - 1] == shift[0][d] && pseg_hi[pns - 1] + 1 == i) {
          pseg_hi[pns - 1] = i;
        } else {
          pseg_lo[pns] = pseg_hi[pns] = i, pseg_shift[pns] = shift[0][d];
          ++pns;
        }
      }
    }
    int k_lo, k_hi;
    run(2, support2_, k_lo, k_hi);
    for (int dk = k_lo; dk <= k_hi; ++dk) {
      const double rz = support2_ - g2[2][dk];
      int j_lo, j_hi;
      run(1, rz, j_lo, j_hi);
      for (int dj = j_lo; dj <= j_hi; ++dj) {
        const std::size_t row = (static_cast<std::size_t>(cell[2][dk]) * n_[1] + cell[1][dj]) * n_[0];
        const auto add = [&](int lo, int hi, double sx) {
          const auto [b0, e] = cell_range(row + lo, row + hi + 1);
          const std::uint32_t b = std::max(b0, first);
          if (b < e) ranges[nr++] = {b, e, sx, shift[1][dj], shift[2][dk]};
        };
        if (periodic_[0]) {
          for (int t = 0; t < pns; ++t) add(pseg_lo[t], pseg_hi[t], pseg_shift[t]);
        } else {
          int i_lo, i_hi;
          run(0, rz - g2[1][dj], i_lo, i_hi);
          add(cell[0][i_lo], cell[0][i_hi], 0.0);
        }
      }
    }
    return nr;
  }

  // stencil_ranges of the sparse form through `cache`: unpruned there, the runs depend on p's
  // cell alone; kept from `first` = 0, they are cut at `first` as stencil_ranges cuts them.
  int cached_stencil_ranges(double px, double py, double pz, std::uint32_t first, Range* ranges,
                            StencilCache& cache) const {
    if (!periodic_[0]) return row_cached_ranges(px, py, pz, first, ranges, cache);
    const std::size_t key =
        (static_cast<std::size_t>(cell_coord(pz, 2)) * n_[1] + cell_coord(py, 1)) * n_[0] + cell_coord(px, 0);
    if (cache.grid != this || cache.build != builds_ || cache.cell != key) {
      cache.grid = this, cache.build = builds_, cache.cell = key;
      cache.count = stencil_ranges(px, py, pz, 0, cache.ranges);
    }
    int nr = 0;
    for (int t = 0; t < cache.count; ++t) {
      const Range& g = cache.ranges[t];
      const std::uint32_t b = std::max(g.begin, first);
      if (b < g.end) ranges[nr++] = {b, g.end, g.sx, g.sy, g.sz};
    }
    return nr;
  }

  // The same for a closed x axis, through the rows of p's (y, z) row kept in `cache`: each
  // row's x segment (the valid cells of the five around p's) is found within the row's run.
  int row_cached_ranges(double px, double py, double pz, std::uint32_t first, Range* ranges, StencilCache& cache) const {
    const int c0 = cell_coord(px, 0), c1 = cell_coord(py, 1), c2 = cell_coord(pz, 2);
    const std::uint64_t yz = static_cast<std::uint64_t>(c2) * static_cast<std::uint64_t>(n_[1]) + static_cast<std::uint64_t>(c1);
    const std::uint64_t nx = static_cast<std::uint64_t>(n_[0]);
    if (cache.grid != this || cache.build != builds_ || cache.yz != yz) {
      cache.grid = this, cache.build = builds_, cache.yz = yz, cache.cell = ~std::size_t{0}, cache.rows = 0;
      for (int dk = -reach; dk <= reach; ++dk) {
        int k = c2 + dk;
        double sz = 0.0;
        if (!wrap(k, sz, 2)) continue;
        for (int dj = -reach; dj <= reach; ++dj) {
          int j = c1 + dj;
          double sy = 0.0;
          if (!wrap(j, sy, 1)) continue;
          const std::uint64_t row = static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(n_[1]) + static_cast<std::uint64_t>(j);
          const RowRun* run = find_row(row);
          if (run) cache.row[cache.rows++] = {run->begin, run->end, row * nx, sy, sz};
        }
      }
    }
    const std::uint64_t lo = static_cast<std::uint64_t>(std::max(0, c0 - reach));
    const std::uint64_t hi = static_cast<std::uint64_t>(std::min(n_[0] - 1, c0 + reach));
    const std::uint64_t* keys = sorted_key_.data();
    int nr = 0;
    for (int t = 0; t < cache.rows; ++t) {
      const StencilCache::Row& r = cache.row[t];
      if (r.end <= first) continue;  // a row wholly before first (a later visit): no run, and no search
      const std::uint64_t* b0 = std::lower_bound(keys + r.begin, keys + r.end, r.first_cell + lo);
      const std::uint64_t* e = std::lower_bound(b0, keys + r.end, r.first_cell + hi + 1);
      const std::uint32_t b = std::max(static_cast<std::uint32_t>(b0 - keys), first), end = static_cast<std::uint32_t>(e - keys);
      if (b < end) ranges[nr++] = {b, end, 0.0, r.sy, r.sz};
    }
    return nr;
  }

  // for_each_neighbour over the sorted positions from `first` on.
  template <class F>
  void visit(double px, double py, double pz, const double* x, const double* y, const double* z, std::uint32_t first,
             F& f, StencilCache* cache) const {
    const auto each = [&](int nb, const std::uint32_t* bq, const double* bx, const double* by, const double* bz,
                          const double* br2) __attribute__((always_inline)) {
      for (int t = 0; t < nb; ++t) f(bq[t], bx[t], by[t], bz[t], br2[t]);
    };
    visit_batches(px, py, pz, x, y, z, first, each, cache);
  }

  // The same, a buffer of neighbours at a time (for_each_later_neighbour_batch).
  template <class G>
  void visit_batches(double px, double py, double pz, const double* x, const double* y, const double* z,
                     std::uint32_t first, G& batch, StencilCache* cache) const {
    Range ranges[max_ranges];
    const int nr = sparse_ && cache ? cached_stencil_ranges(px, py, pz, first, ranges, *cache)
                                    : stencil_ranges(px, py, pz, first, ranges);
    constexpr int capacity = buffer_capacity;
    // room for the vector filter's last group of eight past the capacity
    std::uint32_t bq[capacity + 8];
    double bx[capacity + 8], by[capacity + 8], bz[capacity + 8], br2[capacity + 8];
    const bool vector = vector_ && x == built_[0] && y == built_[1] && z == built_[2];
    const CandidatePoint point{xs_.data(), ys_.data(), zs_.data(), sorted_.data(), px, py, pz, support2_};
    int r = 0;
    std::uint32_t s = nr > 0 ? ranges[0].begin : 0;
    while (r < nr) {
      int nb = 0;
      while (r < nr && nb < capacity) {
        if (vector) {
          nb = filter_candidates_vector(point, ranges, nr, r, s, {bq, bx, by, bz, br2}, nb, capacity);
          if (r == nr) break;
        }
        const Range& g = ranges[r];
        for (; s < g.end && nb < capacity; ++s) {
          const std::uint32_t q = sorted_[s];
          const double dx = px - x[q] + g.sx, dy = py - y[q] + g.sy, dz = pz - z[q] + g.sz;
          const double r2 = dx * dx + dy * dy + dz * dz;
          bq[nb] = q, bx[nb] = dx, by[nb] = dy, bz[nb] = dz, br2[nb] = r2;
          nb += r2 < support2_ ? 1 : 0;
        }
        if (s == g.end && ++r < nr) s = ranges[r].begin;
      }
      batch(nb, bq, bx, by, bz, br2);
    }
  }

  // Sorted positions [b, e) of the particles in cells [first, last) (consecutive linear indices
  // of one row along x). In the sparse form the row's run comes from a hash table of the occupied
  // rows, and the cells within it by a binary search over the row's few particles: two binary
  // searches over all particles a row made a field-scale step's stencils two thirds of it. An
  // empty run may come back as {0, 0}: callers take b < e only.
  std::pair<std::uint32_t, std::uint32_t> cell_range(std::size_t first, std::size_t last) const {
    if (!sparse_) return {cell_start_[first], cell_start_[last]};
    const RowRun* found = find_row(static_cast<std::uint64_t>(first) / static_cast<std::uint64_t>(n_[0]));
    if (!found) return {0, 0};
    const RowRun& run = *found;
    const std::uint64_t* k = sorted_key_.data();
    const std::uint64_t* b = std::lower_bound(k + run.begin, k + run.end, static_cast<std::uint64_t>(first));
    const std::uint64_t* e = std::lower_bound(b, k + run.end, static_cast<std::uint64_t>(last));
    return {static_cast<std::uint32_t>(b - k), static_cast<std::uint32_t>(e - k)};
  }
  // The sparse form's occupied rows along x: a row's linear index (k n_y + j) and its run of
  // sorted positions, in an open-addressing table with linear probing (its size a power of two,
  // at least twice the rows).
  struct RowRun {
    std::uint64_t row;
    std::uint32_t begin, end;
  };
  static constexpr std::uint64_t empty_row = ~std::uint64_t{0};
  // The occupied row's run, or nullptr (none, or not built yet).
  const RowRun* find_row(std::uint64_t row) const {
    if (row_table_.empty()) return nullptr;
    std::size_t slot = row_slot(row);
    while (row_table_[slot].row != row) {
      if (row_table_[slot].row == empty_row) return nullptr;
      slot = (slot + 1) & row_mask_;
    }
    return &row_table_[slot];
  }
  std::size_t row_slot(std::uint64_t row) const {
    return static_cast<std::size_t>((row * 0x9E3779B97F4A7C15ull) >> row_shift_) & row_mask_;
  }
  void mark_first(std::size_t n_marked);  // particles 0..n_marked-1 of the last build
  void build_near(std::size_t n);          // near_ (dense form, cells not many more than particles)
  // mark_prefix_ over the sorted order, particle p marked where marked(p).
  template <class M>
  void fill_marks(M&& marked) {
    const std::size_t n = sorted_.size();
    mark_prefix_.resize(n + 1);
    mark_prefix_[0] = 0;
    for (std::size_t s = 0; s < n; ++s) mark_prefix_[s + 1] = mark_prefix_[s] + (marked(sorted_[s]) ? 1u : 0u);
  }
  // Is test(b, e) true for the sorted range [b, e) of any x segment of a stencil row around p?
  template <class T>
  bool any_segment(double px, double py, double pz, T&& test) const {
    int lo[2], hi[2];
    const int ns = x_segments(px, lo, hi);
    bool found = false;
    for_each_row(py, pz, [&](std::size_t row, double, double) {
      for (int t = 0; t < ns && !found; ++t) {
        const auto [b, e] = cell_range(row + lo[t], row + hi[t] + 1);
        found = test(b, e);
      }
      return !found;
    });
    return found;
  }
  // The stencil's x segments around px, as visit finds them: cells [lo[t], hi[t]] of each row.
  int x_segments(double px, int lo[2], int hi[2]) const {
    const int c0 = cell_coord(px, 0);
    int ns = 0;
    for (int di = -reach; di <= reach; ++di) {
      int i = c0 + di;
      double sx = 0.0;
      if (!wrap(i, sx, 0)) continue;
      if (ns > 0 && hi[ns - 1] + 1 == i) hi[ns - 1] = i;
      else lo[ns] = hi[ns] = i, ++ns;
    }
    return ns;
  }
  void build_sparse(const double* x, const double* y, const double* z, std::size_t n, std::size_t n_marked);
  // Visits the stencil of cells around point p in the fixed z, y, x order of offsets, calling
  // g(cell, sx, sy, sz) with the periodic image shift of that cell; g returns false to stop.
  template <class G>
  void for_each_cell(double px, double py, double pz, G&& g) const {
    const int c0 = cell_coord(px, 0);
    for_each_row(py, pz, [&](std::size_t row, double sy, double sz) {
      for (int di = -reach; di <= reach; ++di) {
        int i = c0 + di;
        double sx = 0.0;
        if (!wrap(i, sx, 0)) continue;
        if (!g(row + static_cast<std::size_t>(i), sx, sy, sz)) return false;
      }
      return true;
    });
  }
  // The stencil's rows along x in the fixed z, y order of offsets: g(first cell of the row,
  // sy, sz) with the row's periodic image shifts; g returns false to stop.
  template <class G>
  void for_each_row(double py, double pz, G&& g) const {
    const int c1 = cell_coord(py, 1), c2 = cell_coord(pz, 2);
    for (int dk = -reach; dk <= reach; ++dk) {
      int k = c2 + dk;
      double sz = 0.0;
      if (!wrap(k, sz, 2)) continue;
      for (int dj = -reach; dj <= reach; ++dj) {
        int j = c1 + dj;
        double sy = 0.0;
        if (!wrap(j, sy, 1)) continue;
        if (!g((static_cast<std::size_t>(k) * n_[1] + j) * n_[0], sy, sz)) return;
      }
    }
  }

  // near_ at the cell of point p (clamped into the grid as the stencil is); near_ must be kept.
  std::uint8_t near_at(double px, double py, double pz) const {
    return near_[(static_cast<std::size_t>(cell_coord(pz, 2)) * n_[1] + cell_coord(py, 1)) * n_[0] + cell_coord(px, 0)];
  }
  int cell_coord(double v, int axis) const {
    int c = static_cast<int>((v - min_[axis]) * inv_size_[axis]);
    if (v < min_[axis]) c = 0;  // outside a closed side: the edge cell (distances still checked)
    return c < 0 ? 0 : (c >= n_[axis] ? n_[axis] - 1 : c);
  }
  // Maps a neighbour cell coordinate into the grid; false if it lies beyond a closed side.
  bool wrap(int& c, double& shift, int axis) const {
    if (c >= 0 && c < n_[axis]) return true;
    if (!periodic_[axis]) return false;
    if (c < 0) {
      c += n_[axis];
      shift = length_[axis];
    } else {
      c -= n_[axis];
      shift = -length_[axis];
    }
    return true;
  }

  Real3 min_{};
  std::array<double, 3> length_{}, size_{}, inv_size_{};
  std::array<int, 3> n_{};
  Bool3 periodic_{};
  double support2_ = 0.0;
  bool sparse_ = false;
  bool closed_dense_ = false;  // dense, no periodic axis (stencil_ranges' common case)
  std::vector<std::uint32_t> cell_start_, sorted_, cell_of_, fill_;  // dense form
  // Dense form: near_[c] != 0 where a particle sits in cell c's stencil (empty: not kept, the
  // stencil is scanned instead). occupied_near is then one lookup.
  std::vector<std::uint8_t> near_, near_scratch_;
  std::vector<std::uint64_t> key_, sorted_key_, radix_scratch_;      // sparse form
  std::vector<RowRun> row_table_;
  std::size_t row_mask_ = 0;
  int row_shift_ = 64;
  // The marks as a count over the sorted order: mark_prefix_[s] marked particles among sorted
  // positions 0..s-1 (empty: none marked). A run of cells is a run of sorted positions in both
  // forms, so a stencil row's marks are one difference, without a per-cell array to clear.
  std::vector<std::uint32_t> mark_prefix_;
  std::vector<std::uint32_t> radix_index_;
  // The vector filter: the positions of the last build in sorted order (xs_[s] = x[sorted_[s]]),
  // which it reads in runs, and the arrays they were copied from (a visit over other arrays
  // takes the scalar loop).
  bool vector_ = false;
  std::uint64_t builds_ = 0;  // builds so far: a StencilCache of an earlier build is refilled
  std::vector<double> xs_, ys_, zs_;
  const double* built_[3] = {nullptr, nullptr, nullptr};
  // build_if_moved: the positions of its last build and their arrays (kept_ is false after a
  // plain build, whose positions are not copied).
  bool kept_ = false;
  std::vector<double> kept_x_, kept_y_, kept_z_;
  const double* kept_from_[3] = {nullptr, nullptr, nullptr};
  void copy_sorted_positions(const double* x, const double* y, const double* z);
};

}  // namespace sphfdem

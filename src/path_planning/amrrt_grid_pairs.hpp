#pragma once
// The planar queries' inner loops over AM-RRT*'s grid cells, and the rewiring's first test over the
// neighbour records they write, two entries at a time (private to the planner's source files).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace amrrt::detail {

/// A motion and its cost-to-come, as a grid entry and a neighbour record both hold them.
template <class Motion>
struct MotionCost {
  Motion* motion;
  double cost;
};

/// Two grid entries by field, so that the distance test takes both in one instruction: the positions
/// as (x, x) and (y, y) pairs, then each entry's (motion, cost). A cell with an odd count leaves the
/// second lane of its last pair a NaN position, never within any radius.
template <class Motion>
struct alignas(16) EntryPair {
  static constexpr double kNoPosition = std::numeric_limits<double>::quiet_NaN();
  double x[2] = {kNoPosition, kNoPosition};
  double y[2] = {kNoPosition, kNoPosition};
  MotionCost<Motion> entry[2] = {{nullptr, 0.0}, {nullptr, 0.0}};
};

/// Calls visit(dx * dx + dy * dy, entry) for each entry of the pairs in [first, last), d = (qx, qy) -
/// position, lane 0 before lane 1: the plain loop of both scans below, on any target.
template <class Motion, class Visit>
void visit_squared_distances(const EntryPair<Motion>* first, const EntryPair<Motion>* last, double qx,
                             double qy, Visit&& visit) {
  for (const EntryPair<Motion>* p = first; p != last; ++p)
    for (int lane = 0; lane < 2; ++lane) {
      const double dx = qx - p->x[lane], dy = qy - p->y[lane];
      visit(dx * dx + dy * dy, p->entry[lane]);
    }
}

/// Writes a neighbour record for every entry scanned, at the end of those kept (within the radius),
/// so that no branch depends on the outcome: the record past the last kept one is scratch (the
/// buffer needs one more than the entries that can be kept). Record has `distance, cost` and then
/// `motion, parent_cost` adjacent, each pair written as one 16-byte store. A record's distance is
/// the square root of dx * dx + dy * dy (d = query - position) and its cost parent_cost + distance,
/// whichever loop computes it. least() is the least cost of the records kept.
template <class Motion, class Record>
class RadiusScan {
  static_assert(offsetof(Record, cost) == offsetof(Record, distance) + sizeof(double) &&
                    offsetof(Record, parent_cost) == offsetof(Record, motion) + sizeof(Motion*) &&
                    sizeof(MotionCost<Motion>) == sizeof(Motion*) + sizeof(double),
                "(distance, cost) and (motion, parent_cost) adjacent");

 public:
  /// bound: the squared radius.
  RadiusScan(double qx, double qy, double bound, Record* out)
      : qx_(qx),
        qy_(qy),
        bound_(bound),
        out_(out)
#if defined(__SSE2__)
        ,
        qx2_(_mm_set1_pd(qx)),
        qy2_(_mm_set1_pd(qy)),
        bound2_(_mm_set1_pd(bound)),
        least2_(_mm_set1_pd(least_))
#endif
  {
  }

  /// The records of the entries in [first, last): SSE2 where the target has it (x86-64's
  /// baseline), else portable().
  void operator()(const EntryPair<Motion>* first, const EntryPair<Motion>* last) {
#if defined(__SSE2__)
    char* out = reinterpret_cast<char*>(out_);
    __m128d least = least2_;
    for (const EntryPair<Motion>* p = first; p != last; ++p) {
      const __m128d dx = _mm_sub_pd(qx2_, _mm_load_pd(p->x)), dy = _mm_sub_pd(qy2_, _mm_load_pd(p->y));
      const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
      const __m128d outside = _mm_cmpnle_pd(d2, bound2_);  // all ones where not kept (a NaN also)
      const int outside_bits = _mm_movemask_pd(outside);
      const __m128d distance = _mm_sqrt_pd(d2);
      const __m128d cost =
          _mm_add_pd(_mm_loadh_pd(_mm_load_sd(&p->entry[0].cost), &p->entry[1].cost), distance);
      // A lane not kept is a NaN (all ones), which _mm_min_pd passes over for its second operand.
      least = _mm_min_pd(_mm_or_pd(cost, outside), least);
      // (motion, cost) copied as two doubles, loaded where stored: a __m128i or a register held
      // from the load above made GCC copy values through the stack (the row loop holds many).
      Record* record = reinterpret_cast<Record*>(out);
      _mm_storeu_pd(&record->distance, _mm_unpacklo_pd(distance, cost));
      _mm_storeu_pd(reinterpret_cast<double*>(&record->motion),
                    _mm_load_pd(reinterpret_cast<const double*>(&p->entry[0])));
      out += step0_[outside_bits];
      record = reinterpret_cast<Record*>(out);
      _mm_storeu_pd(&record->distance, _mm_unpackhi_pd(distance, cost));
      _mm_storeu_pd(reinterpret_cast<double*>(&record->motion),
                    _mm_load_pd(reinterpret_cast<const double*>(&p->entry[1])));
      out += step1_[outside_bits];
    }
    out_ = reinterpret_cast<Record*>(out);
    least2_ = least;
#else
    portable(first, last);
#endif
  }
  /// The same records by plain loops, on any target.
  void portable(const EntryPair<Motion>* first, const EntryPair<Motion>* last) {
    visit_squared_distances(first, last, qx_, qy_, [this](double d2, const MotionCost<Motion>& entry) {
      add(std::sqrt(d2), d2 <= bound_, entry);
    });
  }
  /// One record of distance `distance`, kept or not.
  void add(double distance, bool kept, const MotionCost<Motion>& entry) {
    Record& record = *out_;
    record.distance = distance;
    record.cost = entry.cost + distance;
    std::memcpy(&record.motion, &entry, sizeof entry);
    if (kept) least_ = std::min(least_, record.cost);
    out_ += kept;
  }
  Record* end() const { return out_; }
  double least() const {
#if defined(__SSE2__)
    return std::min({least_, _mm_cvtsd_f64(least2_), _mm_cvtsd_f64(_mm_unpackhi_pd(least2_, least2_))});
#else
    return least_;
#endif
  }

 private:
  double qx_, qy_, bound_;
  Record* out_;
  double least_ = std::numeric_limits<double>::infinity();  // of portable() and add()
#if defined(__SSE2__)
  __m128d qx2_, qy2_, bound2_, least2_;  // of operator()
  // Bytes to the next record after lane 0 and after lane 1, by the movemask of the lanes not
  // kept: a table load, not shifts and masks of the bits. Members on the stack, not static
  // tables: in the shared library those are reached through the GOT, two loads per cell.
  static constexpr std::ptrdiff_t kRecord = sizeof(Record);
  std::ptrdiff_t step0_[4] = {kRecord, 0, kRecord, 0};
  std::ptrdiff_t step1_[4] = {kRecord, kRecord, 0, 0};
#endif
};

/// The first entry nearest to (qx, qy) over the cells scanned, below a starting bound: the
/// squared distance is dx * dx + dy * dy as in RadiusScan, entries taken in their order (lane 0
/// before lane 1, cell after cell), a later one only when strictly nearer. An object across the
/// cells of a query, so that the query and the bound stay in registers between cells (broadcast
/// per cell, they were a sixth of the query's instructions on `obstacle`).
template <class Motion>
class NearestScan {
 public:
  NearestScan(double qx, double qy, double best = std::numeric_limits<double>::infinity())
      : qx_(qx), qy_(qy), best_(best) {}

  /// The entries in [first, last): two tested at once with SSE2 (the rare nearer pair then entry
  /// by entry), else portable().
  void operator()(const EntryPair<Motion>* first, const EntryPair<Motion>* last) {
#if defined(__SSE2__)
    for (const EntryPair<Motion>* p = first; p != last; ++p) {
      const __m128d dx = _mm_sub_pd(qx2_, _mm_load_pd(p->x)), dy = _mm_sub_pd(qy2_, _mm_load_pd(p->y));
      const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
      if (_mm_movemask_pd(_mm_cmplt_pd(d2, best2_)) == 0) continue;
      double lanes[2];
      _mm_storeu_pd(lanes, d2);
      for (int lane = 0; lane < 2; ++lane) offer(lanes[lane], p->entry[lane]);
    }
#else
    portable(first, last);
#endif
  }
  /// The same by plain loops, on any target.
  void portable(const EntryPair<Motion>* first, const EntryPair<Motion>* last) {
    visit_squared_distances(first, last, qx_, qy_,
                            [this](double d2, const MotionCost<Motion>& entry) { offer(d2, entry); });
  }
  /// One entry of key `key` (any ordering key: the non-planar distances use it directly).
  void offer(double key, const MotionCost<Motion>& entry) {
    if (!(key < best_)) return;
    best_ = key;
    nearest_ = &entry;
#if defined(__SSE2__)
    best2_ = _mm_set1_pd(key);
#endif
  }
  double best() const { return best_; }
  const MotionCost<Motion>* nearest() const { return nearest_; }

 private:
  double qx_, qy_, best_;
  const MotionCost<Motion>* nearest_ = nullptr;
#if defined(__SSE2__)
  __m128d qx2_ = _mm_set1_pd(qx_), qy2_ = _mm_set1_pd(qy_), best2_ = _mm_set1_pd(best_);
#endif
};

/// cheaper_through() by a plain loop, on any target.
template <class Record>
std::size_t cheaper_through_portable(const Record* records, std::size_t n, double cost, std::size_t* out) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    out[count] = i;  // written always, kept when cheaper: no branch on the outcome
    count += cost + records[i].distance < records[i].parent_cost;
  }
  return count;
}

/// The indices i of records[0, n) whose parent_cost an edge from a node of cost-to-come `cost` beats,
/// cost + distance < parent_cost, in order into `out` (which holds n); returns their number. Two
/// records per compare with SSE2.
template <class Record>
std::size_t cheaper_through(const Record* records, std::size_t n, double cost, std::size_t* out) {
#if defined(__SSE2__)
  // Index slots to the next after the first and after the second record, by the movemask of
  // the records kept.
  static constexpr std::ptrdiff_t kStep0[4] = {0, 1, 0, 1};
  static constexpr std::ptrdiff_t kStep1[4] = {0, 0, 1, 1};
  const __m128d cost2 = _mm_set1_pd(cost);
  std::size_t* next = out;
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) {
    const __m128d distance = _mm_loadh_pd(_mm_load_sd(&records[i].distance), &records[i + 1].distance);
    const __m128d parent = _mm_loadh_pd(_mm_load_sd(&records[i].parent_cost), &records[i + 1].parent_cost);
    const int kept = _mm_movemask_pd(_mm_cmplt_pd(_mm_add_pd(cost2, distance), parent));
    *next = i;
    next += kStep0[kept];
    *next = i + 1;
    next += kStep1[kept];
  }
  if (i < n) {
    *next = i;
    next += cost + records[i].distance < records[i].parent_cost;
  }
  return static_cast<std::size_t>(next - out);
#else
  return cheaper_through_portable(records, n, cost, out);
#endif
}

}  // namespace amrrt::detail

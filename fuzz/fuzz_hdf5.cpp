// libFuzzer target: the DFAUST-layout HDF5 reader of `baresa train --hdf5` (open_dfaust_hdf5)
// on an arbitrary file, with the 4-vertex tetrahedron as the template; every sequence it lists
// is read back (first, middle and last frame). Seeds: fuzz/corpus/fuzz_hdf5 (small valid
// files and near misses, made by fuzz/tools/make_hdf5_seeds.c).
#include <baresa/core/mesh.hpp>
#include <baresa/model/training_data.hpp>

#include "fuzz_support.hpp"
#include "test_shapes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const baresa::Mesh tetra = baresa::test::tetrahedron();
  const std::string path = baresa::fuzz::scratch() + "/fuzz.h5";
  baresa::fuzz::write_bytes(path, data, size);
  baresa::fuzz::expect_input_error_only([&] {
    const auto set = baresa::open_dfaust_hdf5(path, tetra);
    for (int s = 0; s < set->num_sequences(); ++s) {
      const int n = set->num_frames(s);
      if (n < 1) std::abort();  // the reader promised frames
      std::vector<int> which{0};
      if (n > 2) which.push_back(n / 2);
      if (n > 1) which.push_back(n - 1);
      const auto frames = set->frames(s, which);
      if (frames.size() != which.size()) std::abort();
      for (const auto& V : frames)
        if (V.rows() != 4 || !V.allFinite()) std::abort();
    }
  });
  return 0;
}

/* Writes the seed files of fuzz/corpus/fuzz_hdf5: small DFAUST-layout HDF5 files for the
 * 4-vertex tetrahedron (datasets "<subject>_<sequence>" of shape (4, 3, frames) and "faces"
 * (4, 3)) and near misses (wrong shape, integer coordinates, NaN, a group).
 *   cc fuzz/tools/make_hdf5_seeds.c $(pkg-config --cflags --libs hdf5) -o make_hdf5_seeds
 *   ./make_hdf5_seeds fuzz/corpus/fuzz_hdf5 */
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

static void sequence(hid_t file, const char* name, hid_t type, int frames, int vertices, double poison) {
  double data[64 * 3 * 8];
  hsize_t dims[3] = {(hsize_t)vertices, 3, (hsize_t)frames};
  for (int i = 0; i < vertices * 3 * frames; ++i) data[i] = 0.01 * i;
  if (poison != 0) data[0] = poison;
  hid_t space = H5Screate_simple(3, dims, NULL);
  hid_t d = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(d);
  H5Sclose(space);
}

static void write_faces(hid_t file, int rows) {
  hsize_t dims[2] = {(hsize_t)rows, 3};
  hid_t space = H5Screate_simple(2, dims, NULL);
  hid_t d = H5Dcreate2(file, "faces", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, faces);
  H5Dclose(d);
  H5Sclose(space);
}

static hid_t create(const char* dir, const char* name) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
}

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const char* dir = argv[1];
  hid_t f = create(dir, "valid_f32.h5");
  sequence(f, "50002_jumping", H5T_IEEE_F32LE, 3, 4, 0);
  sequence(f, "50004_punching", H5T_IEEE_F32LE, 2, 4, 0);
  write_faces(f, 4);
  H5Fclose(f);
  f = create(dir, "valid_f64_no_faces.h5");
  sequence(f, "50002_run", H5T_IEEE_F64LE, 5, 4, 0);
  H5Fclose(f);
  f = create(dir, "wrong_vertices.h5");
  sequence(f, "50002_run", H5T_IEEE_F32LE, 2, 5, 0);
  H5Fclose(f);
  f = create(dir, "integer_coordinates.h5");
  sequence(f, "50002_run", H5T_STD_I32LE, 2, 4, 0);
  H5Fclose(f);
  f = create(dir, "nan_frame.h5");
  sequence(f, "50002_run", H5T_IEEE_F64LE, 2, 4, NAN);
  H5Fclose(f);
  f = create(dir, "wrong_faces.h5");
  sequence(f, "50002_run", H5T_IEEE_F32LE, 2, 4, 0);
  write_faces(f, 3);
  H5Fclose(f);
  f = create(dir, "group.h5");
  H5Gclose(H5Gcreate2(f, "50002_run", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Fclose(f);
  return 0;
}

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <baresa/core/error.hpp>
#include <baresa/render/image.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/render/render.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/png_reader.hpp"
#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

bool is_background(const Image& img, int x, int y, const RenderOptions& o = RenderOptions()) {
  const unsigned char* p = img.pixel(x, y);
  return p[0] == o.background[0] && p[1] == o.background[1] && p[2] == o.background[2];
}

// Covered (non-background) pixels inside a rectangle; extents of the coverage.
struct Coverage {
  long count = 0;
  int xmin = 1 << 30, xmax = -1, ymin = 1 << 30, ymax = -1;
};
Coverage coverage(const Image& img, int x0, int y0, int x1, int y1) {
  Coverage c;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      if (!is_background(img, x, y)) {
        ++c.count;
        c.xmin = std::min(c.xmin, x);
        c.xmax = std::max(c.xmax, x);
        c.ymin = std::min(c.ymin, y);
        c.ymax = std::max(c.ymax, y);
      }
  return c;
}

// Pixels darker than any shading of the default surface or background: text.
long dark_pixels(const Image& img, int x0, int y0, int x1, int y1) {
  long n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) {
      const unsigned char* p = img.pixel(x, y);
      if (p[0] < 60 && p[1] < 60 && p[2] < 60) ++n;
    }
  return n;
}

std::string read_all(const std::string& path) { return baresa::test::read_file(path); }

int run(const std::string& args) {
  const std::string cmd = test::cli() + " " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("CRC-32 and Adler-32 match their published check values") {
  const std::string s = "123456789";
  CHECK(crc32(reinterpret_cast<const unsigned char*>(s.data()), s.size()) == 0xCBF43926u);
  const std::string w = "Wikipedia";
  CHECK(adler32(reinterpret_cast<const unsigned char*>(w.data()), w.size()) == 0x11E60398u);
  // Chained computation equals the one-shot one.
  const auto* d = reinterpret_cast<const unsigned char*>(s.data());
  CHECK(crc32(d + 4, 5, crc32(d, 4)) == 0xCBF43926u);
}

TEST_CASE("PNG encoding round-trips through an independent reader") {
  for (auto [w, h] : {std::pair{3, 2}, std::pair{200, 150}, std::pair{1, 1}}) {
    Image img(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        unsigned char* p = img.pixel(x, y);
        p[0] = static_cast<unsigned char>(x * 7 + y);
        p[1] = static_cast<unsigned char>(y * 13);
        p[2] = static_cast<unsigned char>(x ^ y);
      }
    const test::PngInfo info = test::decode_png(encode_png(img));
    CHECK(info.image.width == w);
    CHECK(info.image.height == h);
    CHECK(info.image.rgb == img.rgb);
    // 200 x 150 RGB is 90 150 bytes of scanlines; the smooth ramps filter and compress well.
    if (w == 200) CHECK(encode_png(img).size() < 90150 / 4);
  }
  CHECK_THROWS_AS(encode_png(Image()), InputError);
  CHECK_THROWS_AS(Image(-1, 2), InputError);
}

namespace {

// Deterministic pseudo-random bytes (64-bit LCG, high byte).
std::vector<unsigned char> noise_bytes(size_t n, std::uint64_t seed) {
  std::vector<unsigned char> v(n);
  for (auto& b : v) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    b = static_cast<unsigned char>(seed >> 56);
  }
  return v;
}

std::string inflate_zlib(const std::string& z, test::InflateStats& stats) { return test::zlib_decompress(z, stats); }

}  // namespace

TEST_CASE("the test inflater decodes streams made by zlib itself (fixed and dynamic blocks)") {
  auto from_hex = [](const std::string& h) {
    std::string out;
    for (size_t i = 0; i + 1 < h.size(); i += 2) out.push_back(static_cast<char>(std::stoi(h.substr(i, 2), nullptr, 16)));
    return out;
  };
  // Python: zlib.compress(b"hello hello hello hello\n", 9): one fixed-Huffman block.
  test::InflateStats fixed;
  CHECK(test::zlib_decompress(from_hex("78dacb48cdc9c957c84027b90070be08bb"), fixed) == "hello hello hello hello\n");
  CHECK(fixed.fixed == 1);
  // Python: zlib.compress(b"".join(b"%d,%d;" % (i*i % 97, i % 13) for i in range(150)), 9): dynamic.
  std::string text;
  for (int i = 0; i < 150; ++i) text += std::to_string(i * i % 97) + "," + std::to_string(i % 13) + ";";
  const std::string z = from_hex(
      "78da2d92490e04210cc43ec4a11376f1ff7f8dcd70690935716ae12bdf8912a7953cbbd413a3b493bdf4534719a7ed32"
      "cf68659d15659f5ae23bd94a30304be499c97c325f03c04808bb43a815c2fc204442e815c21e105a13b1e322aa88dd40"
      "f40fc612d141e404b11688de40a488b5418c2ba28b888b5843c41820da5246c28805431f5b15ab8398fa981dc4ac20e6"
      "35c21904bf4070ebf37e30f808b09ad42e7fb86aba7529602b0504aa40201044d7c85205fa9f9305026f5d9743c353ef"
      "cb18b68180201b10711124f6995d98e2cb936469c43853c4049116a28f75458c7f21d747350afa0b9bfc57da980fe66f"
      "1b4c3bbc198ebb3e6f08f5e608e24f130ccb2a9c66e95b6f13550348db8a8cbfde503a84f03df46bc0f5d8ac1a6e5a7f"
      "2110076d8a3046a28a7f6a6180205284b91a711a7635f66601af0a4a99d6b32c8a2aee93ba2aa8d118f561bb169d7eaa"
      "c7e68ff7207ec93d9a00");
  test::InflateStats dynamic;
  CHECK(test::zlib_decompress(z, dynamic) == text);
  CHECK(dynamic.dynamic == 1);
  // A flipped bit anywhere is caught (bad code, wrong output or Adler-32).
  for (size_t at : {size_t(3), size_t(40), size_t(200), z.size() - 2}) {
    std::string bad = z;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    test::InflateStats s;
    CHECK_THROWS(test::zlib_decompress(bad, s));
  }
}

TEST_CASE("zlib_compress round-trips runs, far back-references, noise and empty input") {
  std::vector<std::vector<unsigned char>> inputs;
  inputs.push_back({});                                      // empty stream
  inputs.push_back({42});                                    // one byte
  inputs.push_back(std::vector<unsigned char>(300000, 'a'));  // a run: length-258 matches at distance 1
  // The same 32000 bytes twice: back-references 32000 back (zlib reaches 32768 - 262 = 32506).
  auto far = noise_bytes(32000, 1);
  far.insert(far.end(), far.begin(), far.end());
  inputs.push_back(far);
  auto near = noise_bytes(1000, 2);  // repeats with small changes: short and overlapping matches
  for (int r = 0; r < 200; ++r) {
    std::vector<unsigned char> copy(near.end() - 1000, near.end());
    copy[r * 5 % 1000] ^= 0x5A;
    near.insert(near.end(), copy.begin(), copy.end());
  }
  inputs.push_back(near);
  inputs.push_back(noise_bytes(200000, 3));  // incompressible
  std::string text;
  for (int i = 0; i < 5000; ++i) text += "vertex " + std::to_string(i * 37 % 1001) + " face " + std::to_string(i % 17) + "\n";
  inputs.emplace_back(text.begin(), text.end());
  for (size_t k = 0; k < inputs.size(); ++k) {
    const auto& in = inputs[k];
    CAPTURE(k);
    const std::string z = zlib_compress(in.data(), in.size());
    test::InflateStats stats;
    const std::string out = inflate_zlib(z, stats);
    CHECK(out == std::string(in.begin(), in.end()));
    CHECK(z == zlib_compress(in.data(), in.size()));  // deterministic
    // Never much larger than the input (stored blocks cost 5 bytes per 64 KiB).
    CHECK(z.size() <= in.size() + in.size() / 1000 + 16);
    if (k == 2) CHECK(z.size() < 2000);
    if (k == 3) CHECK(z.size() < 32000 + 3000);  // the second copy is back-references
    if (k == 5) CHECK(stats.stored > 0);
    if (k == 6) CHECK(stats.dynamic > 0);
  }
}

TEST_CASE("PNG encoding is pixel-exact on noise, flat colour and rendered bodies, and compresses renders") {
  SUBCASE("noise stays within a small overhead of the raw size") {
    Image img(300, 200);
    img.rgb = noise_bytes(img.rgb.size(), 7);
    const std::string png = encode_png(img);
    const test::PngInfo info = test::decode_png(png);
    CHECK(info.image.rgb == img.rgb);
    CHECK(info.stored_blocks > 0);
    CHECK(png.size() < img.rgb.size() + img.rgb.size() / 100 + 1000);
  }
  SUBCASE("flat colour compresses to almost nothing") {
    const Image img(640, 480, 200, 30, 90);
    const std::string png = encode_png(img);
    const test::PngInfo info = test::decode_png(png);
    CHECK(info.image.rgb == img.rgb);
    CHECK(info.stored_blocks == 0);
    CHECK(png.size() < 3000);
  }
  SUBCASE("rendered shapes and the MakeHuman body compress at least 5x") {
    std::vector<std::vector<Mesh>> scenes = {
        {test::icosphere(4, 0.3), test::torus(1.0, 0.3, 40, 20)},
    };
    if (test::have_makehuman())
      scenes.push_back({read_mesh(test::makehuman_dir() + "/template.obj")});
    else
      MESSAGE("MakeHuman data absent: the body render is skipped");
    for (size_t k = 0; k < scenes.size(); ++k) {
      CAPTURE(k);
      RenderOptions o;
      o.width = o.height = 400;
      const Image img = render(scenes[k], o);
      const std::string png = encode_png(img);
      const test::PngInfo info = test::decode_png(png);
      CHECK(info.image.width == img.width);
      CHECK(info.image.rgb == img.rgb);
      CHECK(img.rgb.size() >= 5 * png.size());
      CHECK(info.dynamic_blocks > 0);
      int filter_types_used = 0;
      for (int rows : info.filters) filter_types_used += rows > 0;
      CHECK(filter_types_used >= 2);  // the per-row choice is made, not a constant filter
      CHECK(png == encode_png(img));
    }
  }
}

TEST_CASE("write_png writes the file atomically and a reader accepts it") {
  const std::string dir = test::scratch_dir("render-png");
  const std::string path = dir + "/a.png";
  Image img(4, 3, 10, 20, 30);
  write_png(path, img);
  const auto info = test::decode_png(read_all(path));
  CHECK(info.image.rgb == img.rgb);
  CHECK_THROWS_AS(write_png(dir + "/no/such/dir/a.png", img), InputError);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("a sphere renders as a disc of the expected radius") {
  const Mesh sphere = test::icosphere(4, 0.3, Eigen::Vector3d(1, 2, 3));
  RenderOptions o;
  o.width = o.height = 200;
  o.margin = 0.05;
  for (const char* view : {"front", "side", "three-quarter", "back"}) {
    o.view = view;
    const Image img = render({sphere}, o);
    // The sphere's extent fills (1 - 2 margin) of the cell: radius 90 px, centred at 100.
    const double expected = 0.5 * (1 - 2 * o.margin) * 200;
    const Coverage c = coverage(img, 0, 0, 200, 200);
    const double r_area = std::sqrt(c.count / 3.14159265358979);
    CHECK(std::abs(r_area - expected) < 2.0);
    CHECK(std::abs(0.5 * (c.xmax - c.xmin + 1) - expected) < 1.5);
    CHECK(std::abs(0.5 * (c.ymax - c.ymin + 1) - expected) < 1.5);
    CHECK(std::abs(0.5 * (c.xmin + c.xmax + 1) - 100) < 1.5);
    CHECK(std::abs(0.5 * (c.ymin + c.ymax + 1) - 100) < 1.5);
    // Shaded: the light comes from the upper left, so the upper-left part is brighter.
    const unsigned char* ul = img.pixel(70, 70);
    const unsigned char* lr = img.pixel(130, 130);
    CHECK(int(ul[0]) > int(lr[0]) + 20);
  }
}

TEST_CASE("the depth buffer lets the nearer mesh occlude the farther one") {
  // Two overlapping spheres in one mesh: red near the camera (+Z), blue behind it. Draw
  // order must not matter, so try both orders.
  const Mesh near = test::icosphere(3, 0.5, Eigen::Vector3d(0, 0, 1));
  const Mesh far = test::icosphere(3, 0.5, Eigen::Vector3d(0.3, 0, -1));
  for (bool near_first : {true, false}) {
    const Mesh both = near_first ? test::concatenate({near, far}) : test::concatenate({far, near});
    VertexColors c(both.V.rows(), 3);
    for (Eigen::Index i = 0; i < both.V.rows(); ++i) {
      const bool is_near = both.V(i, 2) > 0;
      c.row(i) << (is_near ? 255 : 0), 0, (is_near ? 0 : 255);
    }
    RenderOptions o;
    o.width = o.height = 120;
    const Image img = render({both}, o, {c});
    // The centre of the image sees both spheres; the near (red) one must win.
    int red = 0, blue = 0;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 120; ++x) {
        const unsigned char* p = img.pixel(x, y);
        if (p[0] > 40 && p[2] == 0) ++red;
        if (p[2] > 40 && p[0] == 0) ++blue;
      }
    const unsigned char* mid = img.pixel(60, 60);
    CHECK(int(mid[0]) > 100);
    CHECK(int(mid[2]) == 0);
    // Only a crescent of the far sphere (shifted right) shows.
    CHECK(red > 2 * blue);
    CHECK(blue > 50);
  }
}

TEST_CASE("per-vertex colours and the colormap") {
  const Eigen::VectorXd v = (Eigen::VectorXd(4) << -1, 0, 1, std::nan("")).finished();
  const VertexColors c = colormap(v, 0, 1);
  CHECK(c(0, 0) == 68);  // clamped to viridis(0)
  CHECK(c(0, 2) == 84);
  CHECK(c(2, 0) == 253);  // viridis(1)
  CHECK(c(2, 1) == 231);
  CHECK(c(3, 0) == 128);  // NaN is grey
  const VertexColors cw = colormap(Eigen::VectorXd::Constant(1, 0.0), -1, 1, "coolwarm");
  CHECK(cw(0, 0) == 221);  // zero of a symmetric range is the neutral middle
  CHECK_THROWS_AS(colormap(v, 1, 1), InputError);
  CHECK_THROWS_AS(colormap(v, 0, 1, "jet"), InputError);
  const auto r = scalar_range({v, Eigen::VectorXd::Constant(2, 5.0)});
  CHECK(r[0] == -1);
  CHECK(r[1] == 5);

  // A sphere coloured by height: top yellow-green (high), bottom purple (low).
  const Mesh sphere = test::icosphere(3);
  const VertexColors height = colormap(sphere.V.col(1), -1, 1);
  RenderOptions o;
  o.width = o.height = 100;
  const Image img = render({sphere}, o, {height});
  const unsigned char* top = img.pixel(50, 15);
  const unsigned char* bottom = img.pixel(50, 85);
  CHECK(int(top[1]) > int(top[2]));       // yellowish: green over blue
  CHECK(int(bottom[2]) > int(bottom[1]));  // purple: blue over green
  // An empty colour entry keeps the base colour.
  const Image plain = render({sphere}, o, {VertexColors()});
  CHECK(plain.rgb == render({sphere}, o).rgb);
}

TEST_CASE("a colour bar shows the colormap's ends, labelled, beside the grid") {
  const Mesh sphere = test::icosphere(3);
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.colorbar = true;
  o.colorbar_range = {-0.25, 0.75};
  const Image img = render({sphere}, o, {colormap(sphere.V.col(1), -0.25, 0.75)});
  CHECK(img.width == 400);
  // The strip is on the right: find the bar's column by its top colour, viridis(1).
  int bar_x = -1;
  for (int x = 399; x >= 200; --x) {
    const unsigned char* p = img.pixel(x, 30);
    if (p[0] == 253 && p[1] == 231 && p[2] == 37) bar_x = x;
  }
  REQUIRE(bar_x > 200);
  const unsigned char* low = img.pixel(bar_x, 300 - 30 - 1);
  CHECK(int(low[0]) == 68);  // viridis(0) at the bottom
  CHECK(int(low[2]) == 84);
  // Dark text pixels (the three numbers) to the right of the bar.
  CHECK(dark_pixels(img, bar_x, 0, 400, 300) > 50);
  // The sphere is centred in the narrower grid area, left of the strip.
  const Coverage c = coverage(img, 0, 0, bar_x - 8, 300);
  CHECK(c.xmax < bar_x - 8);
  o.colorbar_range = {1, 1};
  CHECK_THROWS_AS(render({sphere}, o), InputError);
  o.colorbar_range = {0, 1};
  o.width = 60;
  CHECK_THROWS_AS(render({sphere}, o), InputError);  // no room for the bar
}

TEST_CASE("grid layout puts meshes in their cells at one common scale") {
  // Three spheres of radii 1, 0.5, 1 in a 2-column grid: cells (0,0), (1,0), (0,1); the
  // fourth cell stays empty. Colours identify them.
  const std::vector<Mesh> meshes = {test::icosphere(3, 1.0), test::icosphere(3, 0.5, {5, 5, 5}),
                                    test::icosphere(3, 1.0, {-3, 0, 0})};
  std::vector<VertexColors> colors;
  const unsigned char rgb[3][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  for (int k = 0; k < 3; ++k) {
    VertexColors c(meshes[k].V.rows(), 3);
    for (Eigen::Index i = 0; i < c.rows(); ++i) c.row(i) << rgb[k][0], rgb[k][1], rgb[k][2];
    colors.push_back(c);
  }
  RenderOptions o;
  o.width = 400;
  o.height = 300;
  o.columns = 2;
  o.margin = 0.1;
  o.align_bottom = false;
  const Image img = render(meshes, o, colors);
  const int cw = 200, ch = 150;
  const int cell_x[3] = {0, 1, 0}, cell_y[3] = {0, 0, 1};
  // Common scale: the largest extent (diameter 2) fills 80 % of the smaller cell side.
  const double big_r = 0.5 * 0.8 * ch;
  for (int k = 0; k < 3; ++k) {
    const Coverage c = coverage(img, cell_x[k] * cw, cell_y[k] * ch, (cell_x[k] + 1) * cw,
                                (cell_y[k] + 1) * ch);
    const double r = 0.5 * (c.xmax - c.xmin + 1);
    CHECK(std::abs(r - (k == 1 ? 0.5 : 1.0) * big_r) < 1.5);
    const unsigned char* mid = img.pixel(cell_x[k] * cw + cw / 2, cell_y[k] * ch + ch / 2);
    for (int j = 0; j < 3; ++j) {
      if (rgb[k][j] == 0) {
        CHECK(int(mid[j]) == 0);
      } else {
        CHECK(int(mid[j]) > 100);
      }
    }
  }
  CHECK(coverage(img, cw, ch, 2 * cw, 2 * ch).count == 0);

  // With align_bottom (the default) the small sphere stands on the same floor line.
  o.align_bottom = true;
  const Image floor = render(meshes, o, colors);
  const Coverage a = coverage(floor, 0, 0, cw, ch), b = coverage(floor, cw, 0, 2 * cw, ch);
  CHECK(std::abs(a.ymax - b.ymax) <= 1);
}

TEST_CASE("shared_frame keeps the meshes' relative positions") {
  // The same sphere, the second lifted by its diameter: by default both sit on the floor
  // line; in a shared frame the second is drawn higher by its diameter in pixels.
  const Mesh a = test::icosphere(3, 0.5), b = test::icosphere(3, 0.5, {0, 1, 0});
  RenderOptions o;
  o.width = 200;
  o.height = 100;
  o.margin = 0;
  const Image same = render({a, b}, o);
  CHECK(coverage(same, 0, 0, 100, 100).ymax == coverage(same, 100, 0, 200, 100).ymax);
  o.shared_frame = true;
  const Image shared = render({a, b}, o);
  const Coverage ca = coverage(shared, 0, 0, 100, 100), cb = coverage(shared, 100, 0, 200, 100);
  // Window 2 units tall in 100 px: the lift of 1 unit is 50 px.
  CHECK(std::abs((ca.ymax - cb.ymax) - 50) <= 1);
  CHECK(std::abs((ca.ymax - ca.ymin + 1) - 50) <= 1);
}

TEST_CASE("views look along the documented axes") {
  // A box long along X, medium along Z, short along Y... seen from the front it is wide,
  // from the side narrow; three-quarter in between.
  const Mesh b = test::box({-1, -0.2, -0.5}, {1, 0.2, 0.5});
  RenderOptions o;
  o.width = 300;
  o.height = 300;
  o.margin = 0;
  auto width = [&](const char* view) {
    o.view = view;
    const Coverage c = coverage(render({b}, o), 0, 0, 300, 300);
    return static_cast<double>(c.xmax - c.xmin + 1) / (c.ymax - c.ymin + 1);
  };
  CHECK(width("front") == doctest::Approx(2.0 / 0.4).epsilon(0.03));
  CHECK(width("back") == doctest::Approx(2.0 / 0.4).epsilon(0.03));
  CHECK(width("side") == doctest::Approx(1.0 / 0.4).epsilon(0.03));
  CHECK(width("three-quarter") == doctest::Approx((1.0 + 2.0) / std::sqrt(2.0) / 0.4).epsilon(0.03));

  // front: image right is +X; back: image right is -X. Colour the +X end red.
  VertexColors c(8, 3);
  for (int i = 0; i < 8; ++i) c.row(i) << (b.V(i, 0) > 0 ? 255 : 0), 0, 0;
  o.view = "front";
  const Image f = render({b}, o, {c});
  o.view = "back";
  const Image k = render({b}, o, {c});
  CHECK(int(f.pixel(290, 150)[0]) > int(f.pixel(10, 150)[0]));
  CHECK(int(k.pixel(10, 150)[0]) > int(k.pixel(290, 150)[0]));
  CHECK_THROWS_AS(view_rotation("top"), InputError);
  for (const char* v : {"front", "side", "three-quarter", "back"}) {
    const Eigen::Matrix3d R = view_rotation(v);
    CHECK((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(R.determinant() == doctest::Approx(1.0));
  }
}

TEST_CASE("back faces seen through an opening are drawn darker") {
  // A sphere without its front cap: through the opening one sees the inside (back faces).
  const Mesh s = test::icosphere(3);
  Mesh open;
  open.V = s.V;
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const double z = (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2)))(2) / 3;
    if (z < 0.5) keep.push_back(static_cast<int>(f));
  }
  open.F.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) open.F.row(i) = s.F.row(keep[i]);
  RenderOptions o;
  o.width = o.height = 100;
  const Image closed = render({s}, o), hole = render({open}, o);
  CHECK(int(hole.pixel(50, 50)[0]) < int(closed.pixel(50, 50)[0]) - 40);
  CHECK(!is_background(hole, 50, 50));
}

TEST_CASE("bad input is rejected with InputError") {
  const Mesh s = test::icosphere(1);
  RenderOptions o;
  CHECK_THROWS_AS(render({}, o), InputError);
  o.view = "top";
  CHECK_THROWS_AS(render({s}, o), InputError);
  o = RenderOptions();
  o.width = 0;
  CHECK_THROWS_AS(render({s}, o), InputError);
  o = RenderOptions();
  o.supersample = 0;
  CHECK_THROWS_AS(render({s}, o), InputError);
  o = RenderOptions();
  CHECK_THROWS_AS(render({s}, o, {VertexColors(3, 3)}), InputError);  // wrong row count
  CHECK_THROWS_AS(render({s, s}, o, {VertexColors()}), InputError);   // one entry for two
  Mesh bad = s;
  bad.F(0, 0) = 10000;
  CHECK_THROWS_AS(render({bad}, o), InputError);
  bad = s;
  bad.V(0, 0) = std::nan("");
  CHECK_THROWS_AS(render({bad}, o), InputError);
}

TEST_CASE("baresa render CLI") {
  const std::string dir = test::scratch_dir("render-cli");
  const Mesh s = test::icosphere(2);
  write_mesh(dir + "/s.obj", s);
  write_mesh(dir + "/t.ply", test::torus(1, 0.3, 24, 12));
  write_npy(dir + "/h.npy", Eigen::MatrixXd(s.V.col(1)));
  write_npy(dir + "/v.npy", Eigen::MatrixXd(s.V * 2));
  CHECK(run("render " + dir + "/s.obj " + dir + "/t.ply --out " + dir + "/a.png --grid 1 --size 80x120 --view three-quarter --same-frame") == 0);
  const auto info = test::decode_png(read_all(dir + "/a.png"));
  CHECK(info.image.width == 80);
  CHECK(info.image.height == 120);
  CHECK(run("render " + dir + "/s.obj " + dir + "/s.obj --out " + dir + "/b.png --scalars ," + dir +
            "/h.npy --range -1,1 --colormap coolwarm --colorbar --json") == 0);
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --colorbar") == 2);  // no scalars
  CHECK(run("render " + dir + "/v.npy --faces " + dir + "/s.obj --out " + dir + "/c.png") == 0);
  CHECK(std::filesystem::exists(dir + "/c.png"));
  // JSON output is parseable and names the range.
  const std::string json = dir + "/out.json";
  std::system((test::cli() + " render " + dir + "/s.obj --out " + dir + "/d.png --scalars " + dir +
               "/h.npy --json 2>/dev/null > " + json).c_str());
  CHECK(read_all(json).find("\"scalar_range\"") != std::string::npos);
  // --unit mm converts the labels from metres (it does not relabel metres as millimetres).
  std::system((test::cli() + " render " + dir + "/s.obj --out " + dir + "/mm.png --scalars " + dir +
               "/h.npy --colorbar --unit mm --json 2>/dev/null > " + json).c_str());
  {
    const auto j = nlohmann::json::parse(read_all(json));
    CHECK(j["unit"] == "mm");
    CHECK(j["colorbar_range"][1].get<double>() == doctest::Approx(1000.0 * j["scalar_range"][1].get<double>()));
  }
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --scalars " + dir + "/h.npy --unit furlong") == 2);
  CHECK(run("render --help") == 0);
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --view top") == 2);
  CHECK(run("render " + dir + "/s.obj") == 2);                               // no --out
  CHECK(run("render " + dir + "/missing.obj --out " + dir + "/e.png") == 2);  // no such file
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --size 0x5") == 2);
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --scalars " + dir + "/v.npy") == 2);
  CHECK(run("render " + dir + "/v.npy --out " + dir + "/e.png") == 2);  // NPY without --faces
  CHECK(run("render " + dir + "/s.obj --out " + dir + "/e.png --bogus") == 2);
  CHECK(!std::filesystem::exists(dir + "/e.png"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the MakeHuman template renders as a standing figure") {
  if (!test::have_makehuman()) return;
  const Mesh body = read_mesh(test::makehuman_dir() + "/template_low.obj");
  RenderOptions o;
  o.width = 200;
  o.height = 200;
  const Image img = render({body}, o);
  const Coverage c = coverage(img, 0, 0, 200, 200);
  // Height fills 90 % of the image (1.7 m tall); the A-pose width is well under the height.
  CHECK(c.ymax - c.ymin + 1 == doctest::Approx(180).epsilon(0.02));
  CHECK(c.xmax - c.xmin + 1 < 140);
  CHECK(c.xmax - c.xmin + 1 > 60);
}

TEST_CASE("words: title, column, row and cell labels and the colour bar's quantity take their bands") {
  // Two spheres in one row with every kind of text: text pixels appear in each band; with the
  // texts empty the bands take no room and no text pixel is drawn anywhere.
  const Mesh sphere = test::icosphere(3);
  const std::vector<Mesh> two = {sphere, sphere};
  const std::vector<VertexColors> colors = {colormap(sphere.V.col(1), -1, 1), VertexColors()};
  RenderOptions o;
  o.width = 600;
  o.height = 400;
  o.text_size = 16;
  o.ambient = 0.9;  // light shading only: every dark pixel is text
  o.diffuse = 0.1;
  o.back_face_dim = 1.0;
  o.colorbar = true;
  o.colorbar_range = {-1, 1};
  const Image bare = render(two, o, colors);
  CHECK(dark_pixels(bare, 0, 0, 600, 400) > 0);  // the bar's numbers only
  const long numbers = dark_pixels(bare, 0, 0, 600, 400);
  o.colorbar_label = "height above the centre, m";
  const Image with_bar_label = render(two, o, colors);
  CHECK(dark_pixels(with_bar_label, 0, 0, 600, 400) > numbers + 50);  // the quantity along the bar
  // The bar's label sits right of the numbers, in the image's last columns.
  CHECK(dark_pixels(with_bar_label, 600 - 20, 0, 600, 400) > 20);
  CHECK(dark_pixels(bare, 600 - 8, 0, 600, 400) == 0);  // the strip ends half a letter after the numbers

  RenderOptions t = o;
  t.title = "Two spheres";
  t.column_labels = {"left", "right"};
  t.row_labels = {"row"};
  t.cell_labels = {"cell 0", ""};
  const Image img = render(two, t, colors);
  const int title_band = static_cast<int>(std::ceil(1.8 * 1.2 * 16));  // 1.8 x the title's size
  const int column_band = static_cast<int>(std::ceil(1.6 * 16));
  const int row_band = static_cast<int>(std::ceil(1.6 * 16));
  CHECK(dark_pixels(img, 0, 0, 600, title_band) > 30);                           // the title
  CHECK(dark_pixels(img, row_band, title_band, 300, title_band + column_band) > 10);  // "left"
  CHECK(dark_pixels(img, 300, title_band, 480, title_band + column_band) > 10);       // "right"
  CHECK(dark_pixels(img, 0, title_band + column_band, row_band, 400) > 10);            // "row", vertical
  // The bands push the grid: nothing of the spheres in the bands, so no text without text.
  CHECK(coverage(bare, 0, 0, 600, title_band).count > 0);  // without a title the grid starts at the top
  t.title.clear();
  t.column_labels = {"", ""};
  t.row_labels = {""};
  t.cell_labels = {"", ""};
  const Image empty = render(two, t, colors);
  CHECK(empty.rgb == with_bar_label.rgb);  // empty texts: no bands, nothing drawn
  // Cell labels: text in the first cell's top-left corner, none in the second's.
  RenderOptions c = o;
  c.colorbar = false;
  c.cell_labels = {"cell 0", ""};
  const Image cells = render(two, c, colors);
  CHECK(dark_pixels(cells, 0, 0, 150, 40) > 10);
  CHECK(dark_pixels(cells, 300, 0, 450, 40) == 0);
  // Label counts must match the grid.
  t.column_labels = {"one"};
  CHECK_THROWS_AS(render(two, t, colors), InputError);
  t.column_labels.clear();
  t.row_labels = {"a", "b"};
  CHECK_THROWS_AS(render(two, t, colors), InputError);
}

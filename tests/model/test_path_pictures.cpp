// The pictures of the path folders: what each command draws and how it is labelled.
#include <doctest/doctest.h>

#include <baresa/model/path_pictures.hpp>

TEST_CASE("path pictures: interpolation and extrapolation mark their ends, transfer thins, generate is near-square") {
  const baresa::PathPicture line = baresa::interpolation_picture("scans/a.ply", "b.obj", 5, true);
  CHECK(line.file == "strip.png");
  CHECK(line.options.title == "straight line interpolation from a.ply to b.obj, 5 points");
  REQUIRE(line.options.column_labels.size() == 5);
  CHECK(line.options.column_labels.front().find("(A)") != std::string::npos);
  CHECK(line.options.column_labels.back().find("(B)") != std::string::npos);
  CHECK(line.options.width == 1000);

  const baresa::PathPicture shot = baresa::extrapolation_picture("a.obj", "b.obj", 3, 10);
  REQUIRE(shot.options.column_labels.size() == 3);
  CHECK(shot.options.column_labels[1].find("(B)") != std::string::npos);
  CHECK(shot.options.title.find("10 steps") != std::string::npos);  // asked for, though 3 frames came
  CHECK(shot.options.shared_frame);

  const baresa::PathPicture transfer = baresa::transfer_picture("t.ply", 20);  // one in 2 of 20
  CHECK(transfer.shown == std::vector<int>{0, 2, 4, 6, 8, 10, 12, 14, 16, 18});
  CHECK(transfer.options.title == "motion transfer onto t.ply: 20 frames, one in 2 shown");
  CHECK(baresa::transfer_picture("t.ply", 5).shown.size() == 5);

  const baresa::PathPicture sheet = baresa::generation_picture(8);  // 3 x 3 cells
  CHECK(sheet.file == "contact_sheet.png");
  CHECK(sheet.options.columns == 3);
  CHECK(sheet.options.height == 320 * 3 + 40);
  REQUIRE(sheet.options.cell_labels.size() == 8);
  CHECK(sheet.options.cell_labels[7] == "body 7");
}

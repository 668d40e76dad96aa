#include <gtest/gtest.h>

#include "dyra/core/plant.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

TEST(Plant, RevoluteElbowMatchesRemark8) {
  const GeneralizedPlant p = make_manipulator_plant({});
  EXPECT_EQ(p.states(), 4);
  EXPECT_EQ(p.uncertainty.rows(), 4);  // w_M (2), w_Psi (2)
  EXPECT_EQ(p.uncertainty.cols(), 5);  // u (2), z_f, q' (2)
  Matrix a(4, 4);
  a << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_EQ(p.A11, a);
  Matrix b11 = Matrix::Zero(4, 4);
  b11(2, 0) = b11(3, 1) = b11(2, 2) = b11(3, 3) = 1;  // [0 0; I I]
  EXPECT_EQ(p.B11, b11);
  Matrix c11 = Matrix::Zero(5, 4);
  c11(3, 2) = c11(4, 3) = 1;  // q' into the last n rows, z_f row zero
  EXPECT_EQ(p.C11, c11);
  EXPECT_EQ(p.D13.topRows(2), Matrix(Matrix::Identity(2, 2)));
  EXPECT_TRUE(p.D13.bottomRows(3).isZero(0.0));
  EXPECT_EQ(p.C31.topRows(4), Matrix(Matrix::Identity(4, 4)));
  EXPECT_TRUE(p.C31.bottomRows(6).isZero(0.0));
  EXPECT_TRUE(p.D11.isZero(0.0));
  EXPECT_TRUE(p.D31.isZero(0.0));
}

TEST(Plant, GeneralStructureAddsPositions) {
  PlantOptions o;
  o.dof = 2;
  o.structure = Structure::kGeneral;
  const GeneralizedPlant p = make_manipulator_plant(o);
  EXPECT_EQ(p.uncertainty.blocks[1].cols, 1 + 2 + 2);
  EXPECT_EQ(p.C11(3, 0), 1.0);
  EXPECT_EQ(p.C11(4, 1), 1.0);
  EXPECT_EQ(p.C11(5, 2), 1.0);
  EXPECT_EQ(p.C11(6, 3), 1.0);
}

TEST(Plant, P560SelectionsGiveA3x4PsiBlock) {
  PlantOptions o;
  o.dof = 6;
  o.psi_joints = {0, 1, 2};
  o.psi_velocities = {0, 1, 2};
  const GeneralizedPlant p = make_manipulator_plant(o);
  ASSERT_EQ(p.uncertainty.size(), 2u);
  EXPECT_EQ(p.uncertainty.blocks[0].rows, 6);
  EXPECT_EQ(p.uncertainty.blocks[0].cols, 6);
  EXPECT_EQ(p.uncertainty.blocks[1].rows, 3);
  EXPECT_EQ(p.uncertainty.blocks[1].cols, 4);
  EXPECT_EQ(p.B11.rows(), 12);
  EXPECT_EQ(p.B11.cols(), 9);
  EXPECT_EQ(p.B11.rightCols(3).bottomRows(6).topRows(3), Matrix(Matrix::Identity(3, 3)));
  EXPECT_TRUE(p.B11.rightCols(3).bottomRows(3).isZero(0.0));  // no w_Psi on joints 4-6
}

TEST(Plant, BadOptionsAreRejected) {
  PlantOptions o;
  o.psi_joints = {0, 2};
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("psi_joints"), std::string::npos);
  EXPECT_THROW(make_manipulator_plant(o), std::invalid_argument);
  o.psi_joints = {1, 1};
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.dof = 0;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(Plant, BlockChecks) {
  const UncertaintyStructure s = manipulator_uncertainty(2, 2, 3);
  Matrix d = Matrix::Zero(4, 5);
  d(0, 0) = 0.5;
  d(3, 4) = -2.0;
  EXPECT_NO_THROW(check_block_diagonal(s, d));
  const std::vector<double> n = block_norms(s, d);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_DOUBLE_EQ(n[0], 0.5);
  EXPECT_DOUBLE_EQ(n[1], 2.0);
  d(0, 3) = 1e-3;
  EXPECT_THROW(check_block_diagonal(s, d), std::invalid_argument);
  EXPECT_THROW(check_block_diagonal(s, Matrix::Zero(4, 4)), std::invalid_argument);
}

TEST(Plant, ThreeBlocksOfMixedShapes) {
  // blkdiag(1x2, 3x1, 2x2): Delta is 6x5.
  const UncertaintyStructure s{{{"a", 1, 2}, {"b", 3, 1}, {"c", 2, 2}}};
  EXPECT_EQ(s.rows(), 6);
  EXPECT_EQ(s.cols(), 5);
  EXPECT_EQ(s.row_offset(2), 4);
  EXPECT_EQ(s.col_offset(2), 3);
  Matrix d = Matrix::Zero(6, 5);
  d.block(0, 0, 1, 2) << 3.0, 4.0;            // norm 5
  d.block(1, 2, 3, 1) << 1.0, 2.0, 2.0;       // norm 3
  d.block(4, 3, 2, 2) << 0.0, 2.0, 0.0, 0.0;  // norm 2
  EXPECT_NO_THROW(check_block_diagonal(s, d));
  const std::vector<double> n = block_norms(s, d);
  EXPECT_DOUBLE_EQ(n[0], 5.0);
  EXPECT_DOUBLE_EQ(n[1], 3.0);
  EXPECT_DOUBLE_EQ(n[2], 2.0);
  d(1, 3) = 1.0;  // row of b, column of c
  try {
    check_block_diagonal(s, d);
    ADD_FAILURE() << "expected an off-block error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Delta(2, 4) = 1 lies outside the blocks Delta_a (1x2), Delta_b (3x1) and "
                                         "Delta_c (2x2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(check_bounds(s, UncertaintyBounds{1.0, 2.0}), std::invalid_argument);  // two radii, three blocks
  EXPECT_THROW(check_bounds(s, UncertaintyBounds{1.0, -2.0, 1.0}), std::invalid_argument);
  EXPECT_NO_THROW(check_bounds(s, UncertaintyBounds{1.0, 0.0, 1.0}));
  EXPECT_EQ(describe_bounds(s, UncertaintyBounds{1.0, 0.5, 2.0}), "alpha_a = 1, alpha_b = 0.5, alpha_c = 2");
}

TEST(Plant, StructureNamesRoundTrip) {
  for (Structure s : {Structure::kRevolute, Structure::kGeneral}) {
    Structure back;
    ASSERT_TRUE(from_string(to_string(s), &back));
    EXPECT_EQ(back, s);
  }
  Structure unused;
  EXPECT_FALSE(from_string("prismatic", &unused));
}

}  // namespace
}  // namespace dyra

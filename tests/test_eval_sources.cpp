// Several labelled sources in one evaluation: pooling files (boxes of different files stay
// apart), appending batches, and the protocol's multi-source splits (a source's test part never
// trained on; TestPart::Split scores exactly the single-source test rows).

#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/eval/data.hpp>
#include <mlpslam/eval/protocol.hpp>

#include <algorithm>
#include <set>
#include <vector>

using namespace mlpslam;

namespace {

LabelledDataset synthetic(std::uint64_t seed, const char* name) {
    testing::SyntheticDatasetConfig c;
    c.seed = seed;
    c.frames = 12;
    LabelledDataset ds = testing::make_synthetic_dataset(c);
    ds.source = name;
    return ds;
}

eval::ProtocolConfig filtered(std::size_t seeds = 2) {
    eval::ProtocolConfig pc;
    pc.filter.drop_ambiguous = true;
    pc.filter.min_motion_px = 1.0;
    pc.seeds = seeds;
    return pc;
}

}  // namespace

TEST_CASE("pooled files keep their boxes apart", "[eval][sources]") {
    const LabelledDataset a = synthetic(1, "a.csv"), b = synthetic(2, "b.csv");
    // the two files use the same frame indices and track ids: pooled naively they would merge boxes
    const eval::EvalData ea = eval::EvalData::from(a), eb = eval::EvalData::from(b);
    const eval::EvalData pooled = eval::EvalData::pool({a, b});
    REQUIRE(pooled.data.size() == a.size() + b.size());
    REQUIRE(pooled.points.size() == a.size() + b.size());
    CHECK(pooled.data.source == "a.csv + b.csv");
    CHECK(pooled.points.group_depths.group_count() ==
          ea.points.group_depths.group_count() + eb.points.group_depths.group_count());
    for (std::size_t r = 0; r < pooled.data.size(); ++r) CHECK(pooled.points.source_index[r] == r);
    for (std::size_t d = 0; d < kBoxContextFeatureCount; ++d) {
        for (std::size_t r = 0; r < a.size(); ++r) CHECK(pooled.points.box_context(d, r) == ea.points.box_context(d, r));
        for (std::size_t r = 0; r < b.size(); ++r)
            CHECK(pooled.points.box_context(d, a.size() + r) == eb.points.box_context(d, r));
    }
    // the clustering population of a pooled row is that of its own file's box
    for (std::size_t r = 0; r < b.size(); r += 7) {
        const auto mine = pooled.points.group_depths.depths(pooled.points.group[a.size() + r]);
        const auto alone = eb.points.group_depths.depths(eb.points.group[r]);
        CHECK(std::vector<float>(mine.begin(), mine.end()) == std::vector<float>(alone.begin(), alone.end()));
    }
    CHECK(pooled.labels.size() == pooled.data.size());

    LabelledDataset other = b;
    other.extra_columns.back() = "speed";
    CHECK_THROWS_AS(eval::EvalData::pool({a, other}), DataError);
    CHECK_THROWS_AS(eval::EvalData::pool({}), InvalidArgument);
}

TEST_CASE("PointBatchBuilder::append renumbers groups and refuses mixing context with none", "[eval][sources][point_batch]") {
    const eval::EvalData ea = eval::EvalData::from(synthetic(3, "a.csv"));
    PointBatch out;
    PointBatchBuilder::append(ea.points, out);
    PointBatchBuilder::append(ea.points, out);
    const std::size_t n = ea.points.size(), g = ea.points.group_depths.group_count();
    REQUIRE(out.size() == 2 * n);
    for (std::size_t r = 0; r < n; ++r) {
        CHECK(out.group[n + r] == ea.points.group[r] + g);
        CHECK(out.errors(kReprojectionFeature, n + r) == ea.points.errors(kReprojectionFeature, r));
        CHECK(out.depth_m[n + r] == ea.points.depth_m[r]);
    }
    PointBatch plain;
    PointBatchBuilder{}.build(ea.points.errors, {}, ea.points.depth_m, {}, {}, plain);
    CHECK_THROWS_AS(PointBatchBuilder::append(plain, out), InvalidArgument);
}

TEST_CASE("multi-source protocol: each source split on its own, test split never trained on", "[eval][sources]") {
    const eval::EvalData sim = eval::EvalData::from(synthetic(4, "sim.csv"));
    const eval::EvalData real = eval::EvalData::from(synthetic(5, "real.csv"));
    const eval::EvalProtocol alone(real, filtered());
    const eval::EvalProtocol both({&sim, &real}, &real, eval::TestPart::Split, filtered());
    const eval::EvalProtocol sim_only({&sim}, &real, eval::TestPart::Split, filtered());
    for (std::size_t s = 0; s < 2; ++s) {
        const eval::EvalParts a = alone.parts(s), p = both.parts(s), q = sim_only.parts(s);
        // the real test rows are those of the single-source protocol, whatever is trained on
        CHECK(p.test.rows == a.test.rows);
        CHECK(q.test.rows == a.test.rows);
        CHECK(p.test.labels == a.test.labels);
        // training = sim's train part, then real's train part (the single-source one)
        const eval::EvalParts s_alone = eval::EvalProtocol(sim, filtered()).parts(s);
        REQUIRE(p.train.size() == s_alone.train.size() + a.train.size());
        CHECK(std::equal(s_alone.train.rows.begin(), s_alone.train.rows.end(), p.train.rows.begin()));
        CHECK(std::equal(a.train.rows.begin(), a.train.rows.end(), p.train.rows.begin() + s_alone.train.size()));
        CHECK(p.validation.size() == s_alone.validation.size() + a.validation.size());
        const std::set<std::size_t> test(a.test.rows.begin(), a.test.rows.end());
        for (std::size_t k = s_alone.train.size(); k < p.train.size(); ++k) CHECK(test.count(p.train.rows[k]) == 0);
        for (std::size_t k = s_alone.validation.size(); k < p.validation.size(); ++k)
            CHECK(test.count(p.validation.rows[k]) == 0);
        // the real rows of the pooled training part carry real's box context
        for (std::size_t k = 0; k < a.train.size(); ++k)
            CHECK(p.train.points.box_context(0, s_alone.train.size() + k) == a.train.points.box_context(0, k));
    }
    // held out: the test parts of every fit source
    const eval::EvalProtocol held({&sim, &real}, nullptr, eval::TestPart::HeldOut, filtered(1));
    CHECK(held.parts(0).test.size() == eval::EvalProtocol(sim, filtered(1)).parts(0).test.size() + alone.parts(0).test.size());
    // the old constructors are the new one
    const eval::EvalProtocol generalise(sim, real, filtered(1));
    const eval::EvalProtocol general({&sim}, &real, eval::TestPart::All, filtered(1));
    CHECK(generalise.parts(0).test.rows == general.parts(0).test.rows);
    CHECK(generalise.parts(0).train.rows == general.parts(0).train.rows);
    // refused: scoring a fit source on all its rows, a test source against the part, no source
    CHECK_THROWS_AS(eval::EvalProtocol({&sim, &real}, &real, eval::TestPart::All, filtered()), InvalidArgument);
    CHECK_THROWS_AS(eval::EvalProtocol({&sim}, nullptr, eval::TestPart::Split, filtered()), InvalidArgument);
    CHECK_THROWS_AS(eval::EvalProtocol({&sim}, &real, eval::TestPart::HeldOut, filtered()), InvalidArgument);
    CHECK_THROWS_AS(eval::EvalProtocol({}, &real, eval::TestPart::Split, filtered()), InvalidArgument);
}

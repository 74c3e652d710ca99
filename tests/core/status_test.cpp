// The error convention (status.h): a default Status is ok, a failure carries its code and message,
// within() prefixes the message and keeps the code, and every code has a name.
#include "wrinkles/status.h"

#include <gtest/gtest.h>

namespace wr {
namespace {

TEST(Status, DefaultIsOkAndFailureCarriesCodeAndMessage) {
  const Status ok;
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(bool(ok));
  EXPECT_EQ(ok.code, Result::ok);
  EXPECT_EQ(ok.message, "");
  const Status bad = Status::failure(Result::too_large, "big.png: image too large");
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(bool(bad));
  EXPECT_EQ(bad.code, Result::too_large);
  EXPECT_EQ(bad.message, "big.png: image too large");
}

TEST(Status, WithinPrefixesTheMessageAndKeepsTheCode) {
  Status s = Status::failure(Result::data_too_short, "truncated");
  const Status prefixed = std::move(s).within("face.glb: meshes[0]");
  EXPECT_EQ(prefixed.code, Result::data_too_short);
  EXPECT_EQ(prefixed.message, "face.glb: meshes[0]: truncated");
  EXPECT_EQ(Status{}.within("unused").message, "");  // an ok status stays ok and empty
}

TEST(Status, EveryCodeHasADistinctName) {
  EXPECT_STREQ(to_string(Result::ok), "ok");
  EXPECT_STREQ(to_string(Result::file_not_found), "file-not-found");
  EXPECT_STREQ(to_string(Result::gpu_error), "gpu-error");
  EXPECT_EQ(name_table(Result{}).size(), size_t(Result::gpu_error) + 1);  // the table lists every value
  for (size_t i = 0; i < name_table(Result{}).size(); ++i)
    EXPECT_EQ(size_t(name_table(Result{})[i].value), i);
}

}  // namespace
}  // namespace wr

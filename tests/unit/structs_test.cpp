#include "core/structs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace opal::core;

namespace {

// Versioned structs carry no implicit tail padding (opal.h STRUCT CONVENTIONS): version 2
// adds a pair of fields after version 1's last one.
struct Version1 {
    opal_struct_header header;
    uint32_t a;
    uint32_t reserved;
};

struct Version2 {
    opal_struct_header header;
    uint32_t a;
    uint32_t reserved;
    uint32_t b;  // added later: an older caller leaves it out
    uint32_t c;
};

constexpr uint32_t kType = 4242;

}  // namespace

TEST(Structs, OlderSmallerStructGetsDefaultsForNewFields) {
    Version1 old{{kType, sizeof(Version1), nullptr}, 7, 0};
    Version2 out;
    ASSERT_EQ(read_struct(nullptr, &old, kType, sizeof(Version1), "desc", &out), OPAL_OK);
    EXPECT_EQ(out.a, 7u);
    EXPECT_EQ(out.b, 0u);
}

TEST(Structs, NewerLargerStructIsAcceptedOnlyWhenUnknownBytesAreZero) {
    struct Version3 {
        opal_struct_header header;
        uint32_t a, reserved, b, c, d, e;
    } newer{{kType, sizeof(Version3), nullptr}, 1, 0, 2, 3, 0, 0};
    Version2 out;
    EXPECT_EQ(read_struct(nullptr, &newer, kType, sizeof(Version1), "desc", &out), OPAL_OK);
    EXPECT_EQ(out.b, 2u);
    EXPECT_EQ(out.c, 3u);
    newer.e = 5;
    EXPECT_EQ(read_struct(nullptr, &newer, kType, sizeof(Version1), "desc", &out),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_WRONG_STRUCT_SIZE);
    EXPECT_NE(std::strstr(last_error_message(), "desc->header.size"), nullptr);
}

TEST(Structs, WrongTypeTooSmallAndNullAreRejectedWithTheirIds) {
    Version2 in{{kType + 1, sizeof(Version2), nullptr}, 1, 0, 2, 0};
    Version2 out;
    EXPECT_EQ(read_struct(nullptr, &in, kType, sizeof(Version1), "desc", &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_WRONG_STRUCT_TYPE);
    in.header.type = kType;
    in.header.size = 8;
    EXPECT_EQ(read_struct(nullptr, &in, kType, sizeof(Version1), "desc", &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_WRONG_STRUCT_SIZE);
    EXPECT_EQ(read_struct(nullptr, static_cast<const Version2*>(nullptr), kType, sizeof(Version1), "desc", &out),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_NULL_ARGUMENT);
    EXPECT_STREQ(last_error_message(), "desc must not be NULL");
}

TEST(Structs, ChainsFindAllowedStructsAndRejectUnknownDuplicateAndCyclic) {
    opal_struct_header second{20, sizeof(opal_struct_header), nullptr};
    opal_struct_header first{10, sizeof(opal_struct_header), &second};
    const uint32_t allowed[2] = {10, 20};
    const void* found[2];
    ASSERT_EQ(walk_chain(nullptr, &first, "x", allowed, 2, found), OPAL_OK);
    EXPECT_EQ(found[0], &first);
    EXPECT_EQ(found[1], &second);
    const uint32_t only_ten[1] = {10};
    EXPECT_EQ(walk_chain(nullptr, &first, "x", only_ten, 1, found), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT);
    second.type = 10;
    EXPECT_EQ(walk_chain(nullptr, &first, "x", allowed, 2, found), OPAL_ERROR_INVALID_ARGUMENT);
    second.next = &first;  // a cycle of two structs of allowed types
    second.type = 20;
    EXPECT_EQ(walk_chain(nullptr, &first, "x", allowed, 2, found), OPAL_ERROR_INVALID_ARGUMENT);
}

TEST(Structs, ValueChecksNameTheArgument) {
    EXPECT_EQ(check_bool(nullptr, 2, "desc->flag"), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::strstr(last_error_message(), "desc->flag"), nullptr);
    EXPECT_EQ(check_enum(nullptr, 3, 3, "desc->mode"), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_ENUM_OUT_OF_RANGE);
    const float values[2] = {1.0f, INFINITY};
    EXPECT_EQ(check_finite(nullptr, values, 2, "desc->values"), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(last_message_id(), OPAL_MESSAGE_NOT_FINITE);
    EXPECT_NE(std::strstr(last_error_message(), "desc->values[1]"), nullptr);
    EXPECT_EQ(check_enum(nullptr, 2, 3, "desc->mode"), OPAL_OK);
}

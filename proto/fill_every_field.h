#ifndef DRC_PROTO_FILL_EVERY_FIELD_H_
#define DRC_PROTO_FILL_EVERY_FIELD_H_

// For tests (it uses gtest's assertions): fills a message so that a copy or conversion that
// drops or swaps a field shows when the result is compared with the original.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"

namespace drc::testing {

// Sets every field of `message`, recursively, to a value no other field has (numbers and
// strings from *next on, bools true, enums their last value; repeated fields get one message or
// two floats). A field type it does not know fails the test, naming the field.
inline void FillEveryField(google::protobuf::Message* message, int* next) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Reflection* r = message->GetReflection();
  const google::protobuf::Descriptor* d = message->GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const int n = (*next)++;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_MESSAGE:
        if (f->is_repeated()) {
          FillEveryField(r->AddMessage(message, f), next);
        } else {
          FillEveryField(r->MutableMessage(message, f), next);
        }
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        r->SetDouble(message, f, n + 0.5);
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        ASSERT_TRUE(f->is_repeated()) << f->full_name();
        r->AddFloat(message, f, n + 0.25f);
        r->AddFloat(message, f, n + 0.75f);
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        r->SetUInt32(message, f, static_cast<uint32_t>(n));
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        r->SetUInt64(message, f, static_cast<uint64_t>(n));
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        r->SetInt64(message, f, n);
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        r->SetBool(message, f, true);
        break;
      case FieldDescriptor::CPPTYPE_STRING: {
        // Appended, not "s" + to_string(n): GCC 12 at -O3 reports a false -Wrestrict on that.
        std::string value(1, 's');
        value += std::to_string(n);
        r->SetString(message, f, value);
        break;
      }
      case FieldDescriptor::CPPTYPE_ENUM:
        r->SetEnum(message, f, f->enum_type()->value(f->enum_type()->value_count() - 1));
        break;
      default:
        FAIL() << f->full_name() << " has a type FillEveryField does not fill; extend it";
    }
  }
}

}  // namespace drc::testing

#endif  // DRC_PROTO_FILL_EVERY_FIELD_H_

#ifndef DRC_CORE_STATUS_MACROS_H_
#define DRC_CORE_STATUS_MACROS_H_

// The two status macros Debian's abseil (20220623) lacks.
//
//   DRC_RETURN_IF_ERROR(DoThing());           returns the status if it is not OK
//   DRC_ASSIGN_OR_RETURN(auto x, MakeThing()); assigns the value or returns the error

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define DRC_RETURN_IF_ERROR(expr)                                                   \
  do {                                                                              \
    if (::absl::Status drc_status_ = (expr); !drc_status_.ok()) return drc_status_; \
  } while (false)

#define DRC_STATUS_CONCAT_INNER_(a, b) a##b
#define DRC_STATUS_CONCAT_(a, b) DRC_STATUS_CONCAT_INNER_(a, b)

#define DRC_ASSIGN_OR_RETURN(lhs, expr) \
  DRC_ASSIGN_OR_RETURN_IMPL_(DRC_STATUS_CONCAT_(drc_statusor_, __LINE__), lhs, expr)

#define DRC_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr)    \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()

#endif  // DRC_CORE_STATUS_MACROS_H_

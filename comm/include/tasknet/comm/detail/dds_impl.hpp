#pragma once
// Template parts of dds.hpp: they need the Fast DDS entity headers.

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace tasknet::comm {

template <class Type, class PubSubType>
WriteStatus Writer<Type, PubSubType>::write(const Type& sample) {
  const bool ok = writer_->write(const_cast<Type*>(&sample));
  return ok ? WriteStatus::kOk : WriteStatus::kError;
}

template <class Type, class PubSubType>
bool Writer<Type, PubSubType>::wait_for_acknowledgments(std::chrono::milliseconds timeout) {
  const auto seconds = static_cast<std::int32_t>(timeout.count() / 1000);
  const auto nanoseconds = static_cast<std::uint32_t>((timeout.count() % 1000) * 1'000'000);
  return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds, nanoseconds)) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
}

template <class Type, class PubSubType>
int Writer<Type, PubSubType>::matched() const {
  eprosima::fastdds::dds::PublicationMatchedStatus status;
  if (writer_->get_publication_matched_status(status) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    return 0;
  return status.current_count;
}

template <class Type, class PubSubType>
int Reader<Type, PubSubType>::matched() const {
  eprosima::fastdds::dds::SubscriptionMatchedStatus status;
  if (reader_->get_subscription_matched_status(status) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    return 0;
  return status.current_count;
}

template <class Type, class PubSubType>
void Reader<Type, PubSubType>::drain(eprosima::fastdds::dds::DataReader* reader) {
  // Fast DDS holds its reader lock while it calls the listener: take the samples without our own
  // lock held (poll() takes from another thread), then queue them.
  std::vector<Type> taken;
  Type sample;
  eprosima::fastdds::dds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) ==
         eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    if (info.valid_data) taken.push_back(std::move(sample));
  if (taken.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Type& t : taken) queue_.push_back(std::move(t));
  }
  arrived_.notify_all();
  if (on_arrival_) on_arrival_();
}

}  // namespace tasknet::comm

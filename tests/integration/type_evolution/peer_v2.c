/* A "newer build" for the type-evolution test (tests/integration/type_evolution_test.cpp): it
 * speaks JointState as idl/teleop.idl has it plus one member appended at the end (the IDL is
 * generated from idl/teleop.idl at configure time, see CMakeLists.txt). Written against the Cyclone
 * C API directly because it stands for another build of the project, which the project's own DDS
 * layer (bound to the current types) cannot be.
 *   peer_v2 pub DOMAIN N [TOPIC [PARTITION]]          wait for a reader, write N samples
 *                                                      (appended_in_v2 = 42), wait for acks
 *   peer_v2 sub DOMAIN N TIMEOUT [TOPIC [PARTITION]]  print each sample received; exit 0 once N
 *                                                      arrived, 1 on timeout
 * Exit 3 (and "create writer: <rc>" / "create reader: <rc>") if DDS refuses the endpoint, as DDS
 * Security does for a topic the permissions do not grant (tests/integration/security_test.cpp). */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "joint_state_v2.h"

#define TOPIC "evolution/joint_state"

static dds_qos_t* partition_qos(const char* partition) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_partition1(q, partition);
  return q;
}

int main(int argc, char** argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: peer_v2 pub|sub DOMAIN N [TIMEOUT_S]\n");
    return 2;
  }
  const int pub = strcmp(argv[1], "pub") == 0;
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[2]);
  const int n = atoi(argv[3]);
  const int extra = pub ? 4 : 5;  /* index of TOPIC */
  const double timeout_s = !pub && argc > 4 ? atof(argv[4]) : 10.0;
  const char* topic_name = argc > extra ? argv[extra] : TOPIC;
  const char* partition = argc > extra + 1 ? argv[extra + 1] : "";
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    printf("create participant: %d\n", participant);
    return 3;
  }
  const dds_entity_t topic = dds_create_topic(participant, &teleop_msg_JointState_desc, topic_name, NULL, NULL);
  dds_qos_t* pqos = partition_qos(partition);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  int rc = 1;
  if (pub) {
    const dds_entity_t publisher = dds_create_publisher(participant, pqos, NULL);
    const dds_entity_t writer = dds_create_writer(publisher, topic, qos, NULL);
    if (writer < 0) {
      printf("create writer: %d\n", writer);
      fflush(stdout);
      rc = 3;
      goto done;
    }
    dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS);
    dds_publication_matched_status_t m;
    for (int i = 0; i < (int)(timeout_s * 100); ++i) {
      dds_get_publication_matched_status(writer, &m);
      if (m.current_count > 0) break;
      dds_sleepfor(DDS_MSECS(10));
    }
    dds_get_publication_matched_status(writer, &m);
    if (m.current_count == 0) {
      fprintf(stderr, "peer_v2: no reader matched\n");
    } else {
      for (int i = 0; i < n; ++i) {
        teleop_msg_JointState s;
        memset(&s, 0, sizeof s);
        strcpy(s.robot_id, "evolution");
        s.sequence_number = (unsigned long long)(i + 1);
        s.joint_count = 3;
        s.position[0] = i + 1;
        s.appended_in_v2 = 42.0;
        dds_write(writer, &s);
      }
      rc = dds_wait_for_acks(writer, DDS_SECS(5)) == 0 ? 0 : 1;
      printf("peer_v2: wrote %d samples\n", n);
    }
  } else {
    const dds_entity_t subscriber = dds_create_subscriber(participant, pqos, NULL);
    const dds_entity_t reader = dds_create_reader(subscriber, topic, qos, NULL);
    if (reader < 0) {
      printf("create reader: %d\n", reader);
      fflush(stdout);
      rc = 3;
      goto done;
    }
    int got = 0;
    for (int i = 0; i < (int)(timeout_s * 100) && got < n; ++i) {
      void* buf[1] = {NULL};
      dds_sample_info_t info;
      while (got < n && dds_take(reader, buf, &info, 1, 1) > 0) {
        if (info.valid_data) {
          const teleop_msg_JointState* s = buf[0];
          printf("got seq=%llu joint_count=%u pos0=%g appended=%g\n", (unsigned long long)s->sequence_number,
                 (unsigned)s->joint_count, s->position[0], s->appended_in_v2);
          ++got;
        }
        dds_return_loan(reader, buf, 1);
        buf[0] = NULL;
      }
      dds_sleepfor(DDS_MSECS(10));
    }
    fflush(stdout);
    printf("received %d samples\n", got);
    fflush(stdout);
    rc = got == n ? 0 : 1;
  }
done:
  /* Every path deletes the participant: leaving it to exit with DDS Security's plugins still running
     crashed the process now and then (exit 139 instead of 3 under load). */
  dds_delete_qos(pqos);
  dds_delete_qos(qos);
  dds_delete(participant);
  return rc;
}

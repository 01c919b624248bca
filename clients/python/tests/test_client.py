"""The client against the real server: `clarifind serve` started here on a loopback port.

The binary is $CLARIFIND_BIN, else target/release/clarifind or target/debug/clarifind of
this checkout.
"""

import os
import signal
import subprocess
import unittest
from pathlib import Path

from clarifind_client import AnswerNotUnderstood, ClarifindError, Client, Session

ROOT = Path(__file__).resolve().parents[3]


def binary() -> str:
    if os.environ.get("CLARIFIND_BIN"):
        return os.environ["CLARIFIND_BIN"]
    for p in (ROOT / "target/release/clarifind", ROOT / "target/debug/clarifind"):
        if p.exists():
            return str(p)
    raise unittest.SkipTest("no clarifind binary: cargo build -p clarifind first")


class AgainstTheServer(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.proc = subprocess.Popen(
            [binary(), "serve", "--addr", "127.0.0.1:0", "--model", "models/cooccur.json"],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        line = cls.proc.stdout.readline().strip()
        if not line.startswith("listening on "):
            cls.proc.kill()
            raise RuntimeError(f"server did not start: {line!r}")
        cls.url = line[len("listening on "):]

    @classmethod
    def tearDownClass(cls):
        cls.proc.send_signal(signal.SIGTERM)
        cls.proc.wait(timeout=10)

    def test_a_whole_dialogue(self):
        s = Session.start("the silver fork", base_url=self.url, theta=0.99)
        self.assertEqual([u["value"] for u in s.understood], ["silver", "fork"])
        q = s.question
        self.assertIsNotNone(q)
        self.assertTrue(q.text.endswith("?"))
        with self.assertRaises(AnswerNotUnderstood) as e:
            # Words that name no value of any type: any question may come first.
            s.answer("zzzq xqq")
        self.assertEqual(e.exception.accepted, q.choices)
        self.assertEqual(s.question, q, "an answer that fits nothing changes nothing")
        turns = 0
        while s.question is not None:
            s.answer("don't know" if turns == 0 else s.question.choices[0])
            turns += 1
        r = s.result
        self.assertTrue(s.done)
        self.assertAlmostEqual(sum(p for _, p in r.rooms), 1.0, places=9)
        self.assertEqual(r.room, r.rooms[0][0])
        self.assertEqual(len(s.transcript()), turns)
        s.delete()
        with self.assertRaises(ClarifindError) as e:
            s.transcript()
        self.assertEqual(e.exception.status, 404)

    def test_an_answer_that_says_where_the_object_is(self):
        s = Session.start("the silver fork", base_url=self.url, theta=0.99)
        self.assertEqual(s.also, [])
        s.answer("it's in the dining room")
        self.assertEqual(s.also, ["room=dining room"])
        while s.question is not None:
            s.answer(s.question.choices[0])
        self.assertEqual(s.result.room, "dining room")
        s = Session.start("the silver fork", base_url=self.url, theta=0.99)
        s.answer("no idea, but it's not in the kitchen")
        self.assertEqual(s.also_ruled_out, ["room=kitchen"])

    def test_a_location_question_says_the_room(self):
        s = Session.start("the fork in the kitchen", base_url=self.url, theta=0.99)
        self.assertEqual(s.question.stage, "location")
        self.assertEqual(s.question.room, ("kitchen", 1.0))
        s = Session.start("the silver fork", base_url=self.url, theta=0.99)
        self.assertEqual(s.question.stage, "room")
        self.assertIsNone(s.question.room)

    def test_an_answer_no_word_list_names(self):
        s = Session.start("the basket", base_url=self.url, theta=0.99)
        self.assertIsNone(s.read_as)
        s.answer("the mop")
        self.assertEqual(s.read_as, '"mop" as broom by WordNet kin')

    def test_what_the_description_rules_out(self):
        s = Session.start("a fork that isn't in the kitchen", base_url=self.url, theta=0.0)
        self.assertEqual(
            [(u["type"], u["value"]) for u in s.ruled_out], [("room", "kitchen")]
        )
        self.assertTrue(s.done)
        self.assertNotEqual(s.result.room, "kitchen")
        self.assertEqual(dict(s.result.rooms)["kitchen"], 0.0)
        self.assertEqual(Session.start("the fork", base_url=self.url).ruled_out, [])
        # The rooms a robot searched in vain, given by the caller.
        s = Session.start("the fork", base_url=self.url, theta=0.0, ruled_out={"room": ["kitchen"]})
        self.assertEqual(s.ruled_out[0]["backoff"], "given by the caller")
        r = Client(self.url).predict({"class": "fork"}, ruled_out={"room": ("kitchen", "dining room")})
        self.assertEqual(dict(r.rooms)["kitchen"], 0.0)
        self.assertEqual(dict(r.rooms)["dining room"], 0.0)

    def test_predict_and_errors(self):
        c = Client(self.url)
        self.assertEqual(c.health()["status"], "ok")
        r = c.predict({"class": "toothbrush"})
        self.assertEqual(r.questions_asked, 0)
        self.assertEqual(len(r.rooms), 7)
        with self.assertRaises(ClarifindError) as e:
            c.start("the zorblaxian quux")
        self.assertEqual(e.exception.status, 422)
        with self.assertRaises(ClarifindError) as e:
            c.start("the fork", theta=3)
        self.assertEqual(e.exception.status, 400)
        self.assertIn("theta", e.exception.message)
        with self.assertRaises(ClarifindError) as e:
            Client("http://127.0.0.1:9", timeout=2).health()
        self.assertEqual(e.exception.status, 0)


if __name__ == "__main__":
    unittest.main()

"""The words the command interpreter knows: verbs and their synonyms, the small words it
skips, and the words that join commands. Every list is ours (the paper gives one example,
"pick up the red cup", Sec. 2); ``docs/commands.md`` is the reference."""

from __future__ import annotations

#: Verbs by meaning. "take" and "get" mean pick unless "from" follows ("take X from Anna").
PICK = ("pick", "grab", "take", "lift", "grasp", "get", "fetch", "collect", "seize")
PUT = ("put", "place", "set", "lay", "leave", "drop", "stand", "rest")
GIVE = ("hand", "give", "pass", "bring", "deliver", "offer")
RECEIVE = ("receive", "accept")
REACH = ("reach", "move", "go", "approach", "head")
RETRACT = ("retract", "withdraw", "retreat")
HOME = ("return", "home", "park")
#: Two-word verbs: the second word is a particle ("pick up", "back off").
PARTICLES = ("up", "down", "out", "over", "off", "away", "back")

#: Every word that can start a command (for splitting "X and Y" and for "did you mean").
VERBS = frozenset(
    PICK + PUT + GIVE + RECEIVE + REACH + RETRACT + HOME + ("back", "come", "pull", "step")
)

#: Words dropped wherever they stand: articles, politeness, fillers.
SKIP = frozenset(
    "the a an please kindly now first next finally afterwards also just thanks robot "
    "carefully gently slowly".split()
)
#: Word sequences dropped at the start of a command ("could you ...").
PREFIXES = (
    ("i", "would", "like", "you", "to"),
    ("i", "d", "like", "you", "to"),
    ("i", "want", "you", "to"),
    ("could", "you"),
    ("can", "you"),
    ("would", "you"),
    ("will", "you"),
    ("after", "that"),
    ("thank", "you"),
)
#: Words that end one command and start the next.
SEPARATORS = frozenset({",", ";", ".", "then"})

#: Prepositions of "put X on Y".
ON = ("on", "onto", "upon", "in", "into")
#: "on top of", "in front of"-style three-word prepositions read as "on".
ON_TOP_OF = ("on", "top", "of")
TO = ("to", "towards", "toward", "for")
FROM = ("from",)

#: Words for a person when the scene has exactly one (else the command must name them).
SOMEONE = frozenset({"person", "human", "user", "operator", "me", "them", "him", "her"})
#: Possessive words for the last person named ("her hand"); "my" is the speaker's.
POSSESSIVE = frozenset({"her", "his", "their", "my"})
#: Pronouns for the object held or last named.
IT = frozenset({"it", "that", "this", "itself"})

#: Where the robot starts and rests: words of "go home", "return to the home position".
HOME_WORDS = frozenset({"home", "position", "pose", "configuration", "start", "rest"})

NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def count(n: int) -> str:
    """A number in words ("two") up to ten, else in digits."""
    return NUMBERS[n] if n < len(NUMBERS) else str(n)
